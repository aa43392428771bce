"""Pure, scalar-generic numerical models of the arms (no Drake systems)."""

from drake_flex.models.rigid2 import RigidTwoLinkModel

__all__ = ["RigidTwoLinkModel"]
