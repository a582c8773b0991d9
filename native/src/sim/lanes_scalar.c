/* lanes_scalar.c - the batch kernel at one lane (lanes/fly_lanes.h), every build. */
#define QS_W 1
#define QS_LANES_ENTRY qs_lanes_fly_scalar
#include "lanes_levels.h"
QS_LANES_ZERO_BY_STORES
#include "../lanes/fly_lanes.h"
