"""Builds the C99 core (native/) into quadsmc._core through cffi at `pip install`."""
from setuptools import setup

setup(cffi_modules=["src/quadsmc/_build.py:ffibuilder"])
