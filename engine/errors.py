"""The error types of MBMAP. Every message names what is at fault: module, body, parameter,
joint, file path or sample time."""


FACTS = ("module", "parameter", "joint", "quantity", "value", "limit", "limit_of", "unit", "time")


class _Facts:
    """What a message is about, as attributes a program reads instead of the text: `module`
    (0-based index in the robot), `parameter` (name), `joint` (name), `quantity` ("position",
    "velocity", "parameter", ...), `value` and `limit` (SI, in `unit`), `limit_of` (the
    parameter whose value the limit is, when it is one), `time` [s] of the sample at fault. Each is None when unknown; the message text is the same either way."""

    def __init__(self, *args, **facts):
        super().__init__(*args)
        self._set_facts(facts)

    def _set_facts(self, facts: dict) -> None:
        bad = set(facts) - set(FACTS)
        if bad:
            raise TypeError(f"unknown error fact(s): {', '.join(sorted(bad))}")
        for name in FACTS:
            setattr(self, name, facts.get(name))

    def add_facts(self, **facts):
        """Fill in facts not yet known (e.g. the module index, known to the caller); self."""
        for name, value in facts.items():
            if name not in FACTS:
                raise TypeError(f"unknown error fact {name!r}")
            if getattr(self, name, None) is None:
                setattr(self, name, value)
        return self

    def facts(self) -> dict:
        """The known facts, name -> value."""
        return {n: getattr(self, n, None) for n in FACTS if getattr(self, n, None) is not None}


class MBMAPError(_Facts, Exception):
    """Base of every error MBMAP raises for bad input (as opposed to internal failures).
    Keyword arguments are facts (see `FACTS`): `MBMAPError(message, parameter="h_j")`."""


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


class PhysicsWarning(_Facts, UserWarning):
    """Physically doubtful but computable input, e.g. inertia that breaks the triangle inequality."""


class OverrideWarning(UserWarning):
    """An explicit argument replaces what the model carries from its robot description
    (e.g. a base motion given to evaluate while the robot has its own)."""


class ConditioningWarning(_Facts, UserWarning):
    """A closed loop passes close to a singular pose; results there are sensitive."""
