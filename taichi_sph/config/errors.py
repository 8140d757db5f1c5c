"""The project's exception types: each carries one message meant for the user."""


class SPHError(Exception):
    """Base class: the command line prints the message and exits non-zero, with no traceback."""


class ConfigError(SPHError):
    """A bad scene file, parameter, flag or output path."""


class SimulationDiverged(SPHError):
    """The run became non-physical: a NaN or infinite velocity, or one that takes the step
    below a nanosecond ("velocity"), a density far
    above rest ("density"), neighbour lists overflowing ("neighbours"), or the pressure
    solver's own rule (WCSPH: a speed above the sound speed, "speed"; DFSPH: a solve that did
    not converge, "solve"). `quantity` names which, `time` says when."""

    def __init__(self, message, quantity, time):
        super().__init__(message)
        self.quantity = quantity
        self.time = time


class NoRoom(SPHError, ValueError):
    """Something to put into a run that does not fit where it was asked (Simulation.drop_box)."""


class TooManyFields(SPHError, RuntimeError):
    """More simulations and pictures alive at once than Taichi has field trees for
    (core/fields.py): the message says how many are held."""
