"""Time-step limits (../shared/notes/physics.md; Monaghan 1992, Brackbill et al. 1992).

h here is the smoothing length, half the support radius. Each limit is scaled by the
user's `time_step_factor`; the step is the smallest, and its name says which one binds."""

import math


def limits(smoothing_length, sound_speed, max_speed, viscosity, max_acceleration,
           rest_density, sigma, surface_tension_on, factor=1.0):
    """Dict of limit name -> largest stable time step in seconds."""
    h = smoothing_length
    out = {"acoustic": 0.25 * h / (sound_speed + max_speed)}
    if viscosity > 0:
        out["viscous"] = 0.125 * h * h / viscosity
    if max_acceleration > 0:
        out["body force"] = 0.25 * math.sqrt(h / max_acceleration)
    if surface_tension_on and sigma > 0:
        out["capillary"] = 0.25 * math.sqrt(rest_density * h**3 / (2.0 * math.pi * sigma))
    return {name: factor * dt for name, dt in out.items()}


def choose(limits_by_name):
    """(dt, name) of the binding limit."""
    name = min(limits_by_name, key=limits_by_name.get)
    return limits_by_name[name], name
