"""A built case's paddle motion: the prescribed law, or an absorbing piston with its own gauge and
filters.
"""

from __future__ import annotations

import math
from typing import Any

from sphflume.build.setup import Setup, absorption_offset_limit
from sphflume.build.waves import wave_numbers
from sphflume.probes.gauges import WaveGauges
from sphflume.sph.kernels import make_kernel, support_radius
from sphflume.wavemaker.absorption import (
    ABSORPTION_DRIFT_PERIODS,
    AbsorbingPiston,
    gauge_lag_time,
    slow_filters_lead,
)


def paddle_motion(setup: Setup) -> Any:
    """The case's paddle motion; with active absorption a fresh absorbing piston (it has
    state, so each model gets its own)."""
    wavemaker = setup.case.wavemaker
    if getattr(wavemaker, "absorption", "none") != "active":
        return setup.motion
    waves = wave_numbers(setup.case, setup.profile)
    omega = 2.0 * math.pi / waves.period
    kernel = make_kernel(setup.case.numerics.kernel, setup.h)
    support = support_radius(kernel)
    gauge_offset = support + setup.dx  # the kernel then lies in the fluid alone
    gauge = WaveGauges(
        ["paddle"],
        [setup.profile.x_start],
        [setup.profile.bed_level_at(setup.profile.x_start)],
        setup.profile.wall_top,
        setup.profile.still_water_level,
        setup.dx,
        kernel,
        support,
    )
    return AbsorbingPiston(
        target=setup.motion,
        gain=omega * waves.stroke / waves.height,  # omega / (H/S)
        celerity=waves.wavelength / waves.period,
        gauge_offset=gauge_offset,
        face_x=setup.profile.x_start,
        measure=gauge.at,
        drift_time=ABSORPTION_DRIFT_PERIODS * wavemaker.period,
        offset_limit=absorption_offset_limit(setup),
        lag_time=gauge_lag_time(
            gauge_offset,
            waves.wavelength,
            omega,
            slow_filters_lead(AbsorbingPiston.MEAN_PERIODS, ABSORPTION_DRIFT_PERIODS),
        ),
    )
