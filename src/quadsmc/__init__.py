"""quadsmc: robust sliding-mode flight control of quadrotors.

    import quadsmc
    scenario = quadsmc.load_scenario("paper")
    result = quadsmc.simulate(scenario, controller="ftsmc")
    result.metrics["x"]["settling_time_2pct"]
"""
from .scenario import Scenario, ScenarioError, load_scenario, preset_names
from .simulate import DomainExit, Result, simulate

__version__ = "0.1.0"
__all__ = ["Scenario", "ScenarioError", "load_scenario", "preset_names", "simulate", "Result",
           "DomainExit", "__version__"]
