"""The module library: module types, their parameter schemas, and robots built from them."""
from .registry import all_types, lookup
from .robot import ModuleSpec, RobotSpec

__all__ = ["all_types", "lookup", "ModuleSpec", "RobotSpec"]
