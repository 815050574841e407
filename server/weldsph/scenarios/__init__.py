"""Built-in welding scenarios (the thesis's five cases as TOML files) and their loader."""

from .loader import (BuiltScenario, Body, Scenario, ScenarioError, list_scenarios,  # noqa: F401
                     load_scenario)
