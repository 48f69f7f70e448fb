"""The error types of MBMAP. Every message names what is at fault: module, body, parameter,
joint, file path or sample time."""


class MBMAPError(Exception):
    """Base of every error MBMAP raises for bad input (as opposed to internal failures)."""


class ModelError(MBMAPError):
    """A module, body or parameter is invalid (negative mass, non-PSD inertia, NaN, ...)."""


class AssemblyError(MBMAPError):
    """A robot cannot be assembled, or a closed loop cannot close at some sample."""


class SingularityError(AssemblyError):
    """A closed loop's passive-joint Jacobian is singular at some sample."""


class TrajectoryError(MBMAPError):
    """A trajectory is malformed or leaves a joint's position, velocity or acceleration limits."""


class ProjectFileError(MBMAPError):
    """A project, robot description or preset file cannot be read or written."""


class PhysicsWarning(UserWarning):
    """Physically doubtful but computable input, e.g. inertia that breaks the triangle inequality."""


class OverrideWarning(UserWarning):
    """An explicit argument replaces what the model carries from its robot description
    (e.g. a base motion given to evaluate while the robot has its own)."""


class ConditioningWarning(UserWarning):
    """A closed loop passes close to a singular pose; results there are sensitive."""
