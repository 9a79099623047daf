"""The ``[wavemaker]`` section of a case: no paddle, a piston or flexible piston of regular waves,
or a piston of an irregular sea (a JONSWAP spectrum or a replayed signal), each a ``kind``.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from sphflume.case.fields import PositiveFloat, Real, Section


class NoWavemaker(Section):
    kind: Literal["none"]


class _PaddleWaves(Section):
    period: PositiveFloat = Field(description="Wave period T (s).")
    ramp_periods: Real = Field(
        2.0, ge=0.0, le=20.0, description="Length of the smooth start of the motion, in periods."
    )


class PistonWavemaker(_PaddleWaves):
    kind: Literal["piston"]
    stroke: PositiveFloat | None = Field(None, description="Full paddle stroke S (m).")
    wave_height: PositiveFloat | None = Field(
        None, description="Target wave height H (m); the stroke follows from Biesel's theory."
    )
    periods: PositiveFloat | None = Field(
        None,
        description="Length of the wave train in periods, the last ramp_periods of them "
        "ramping down; then the target is still water (default: waves for the whole run).",
    )
    order: Literal[1, 2] = Field(
        1,
        description="Order of the paddle motion: 1 (Biesel's linear transfer) or 2, which adds "
        "Madsen's (1971) second-harmonic motion so that the paddle makes no spurious free "
        "second harmonic (Stokes waves only: refused for an Ursell number H L^2/d^3 of 26 or "
        "more).",
    )
    absorption: Literal["none", "active"] = Field(
        "active",
        description='"active" (the default): the paddle also absorbs the waves that come back '
        "to it, its velocity corrected by -G (eta_measured - eta_target) from the free surface "
        "measured in front of it (Schaffer & Klopman 2000; G = omega / (H/S), sqrt(g/d) in "
        'shallow water; docs/user-guide/wavemakers.md). "none": the paddle follows its target '
        "motion and reflects what comes back (the seed paper's paddle). A run saved before "
        'this default changed, without the key, ran with "none".',
    )

    @model_validator(mode="after")
    def _stroke_or_height(self) -> PistonWavemaker:
        if (self.stroke is None) == (self.wave_height is None):
            raise ValueError("give exactly one of stroke or wave_height")
        return self


class FlexiblePistonWavemaker(_PaddleWaves):
    kind: Literal["flexible_piston"]
    wave_height: PositiveFloat = Field(description="Target wave height H (m).")


class _IrregularSea(Section):
    """What every irregular sea from a piston has: its Hm0 and Tp, the band of frequencies
    made, the ramp and the absorption."""

    significant_wave_height: PositiveFloat = Field(
        description="Target spectral significant wave height Hm0 = 4 sqrt(m0) (m)."
    )
    peak_period: PositiveFloat = Field(
        description="Target peak period Tp (s): the ramp, the absorber's filters and the "
        "analysis band take it."
    )
    frequency_range: tuple[PositiveFloat, PositiveFloat] = Field(
        (0.5, 3.0),
        description="Lowest and highest frequency made, in multiples of the peak frequency "
        "1/Tp (0 < low < 1 < high); the energy outside is not made (1 % of a JONSWAP sea's at "
        "the default).",
    )
    ramp_periods: Real = Field(
        2.0, ge=0.0, le=20.0, description="Length of the smooth start, in peak periods."
    )
    absorption: Literal["none", "active"] = Field(
        "active",
        description='"active" (the default): the paddle absorbs the waves that come back to '
        "it, with the gain and filters of the peak period (a wave of another frequency is "
        'absorbed in part; docs/user-guide/wavemakers.md). "none": it reflects them.',
    )

    @field_validator("frequency_range")
    @classmethod
    def _range_around_the_peak(cls, value: tuple[float, float]) -> tuple[float, float]:
        low, high = value
        if not low < 1.0 < high:
            raise ValueError("low < 1 < high, in multiples of the peak frequency 1/Tp")
        return value

    @property
    def period(self) -> float:
        """The period that sets the ramp, the absorber's filters and the analysis: Tp."""
        return self.peak_period

    @property
    def wave_height(self) -> float:
        """The height wave checks and Q* are of: Hm0."""
        return self.significant_wave_height


class SpectrumPistonWavemaker(_IrregularSea):
    """A piston making an irregular sea from a JONSWAP spectrum (sphflume.wavemaker.sea_state)."""

    kind: Literal["piston_spectrum"]
    spectrum: Literal["jonswap"] = Field(
        "jonswap", description='The spectrum\'s shape: "jonswap" (gamma = 1: Pierson-Moskowitz).'
    )
    gamma: Real = Field(3.3, ge=1.0, le=20.0, description="Peak enhancement factor.")
    components: int | None = Field(
        None,
        ge=10,
        le=5000,
        description="Number of frequency components, equally spaced over frequency_range; "
        "the series repeats after components / ((high - low) / Tp) seconds (default: enough "
        "not to repeat within run.duration, at least 200, at most 2000).",
    )
    seed: int = Field(
        0, ge=0, description="Seed of the components' random phases: same seed, same sea."
    )


class SeriesPistonWavemaker(_IrregularSea):
    """A piston replaying a laboratory's signal from a CSV file (sphflume.wavemaker.sea_state)."""

    kind: Literal["piston_series"]
    file: str = Field(
        min_length=1,
        description="CSV file with a header line, time (s) and signal (m) as its first two "
        "columns, uniformly sampled; a relative path is from the case file's folder. The "
        "record is taken as one period: a run longer than it repeats it.",
    )
    signal: Literal["elevation", "displacement"] = Field(
        "elevation",
        description='"elevation": the target free surface at the paddle (made through '
        'Biesel\'s transfer, component by component); "displacement": the paddle motion.',
    )
    significant_wave_height: PositiveFloat = Field(
        description="The sea's Hm0 (m): for the wave checks, and Q* where no toe analysis "
        "measures it; validate warns when the signal's own differs by more than 10 %."
    )
    frequency_range: tuple[PositiveFloat, PositiveFloat] = Field(
        (0.3, 4.0),
        description="The signal's components kept, in multiples of 1/Tp (0 < low < 1 < high): "
        "below, a paddle would need ever larger strokes for ever longer waves.",
    )


IRREGULAR_WAVEMAKERS = (SpectrumPistonWavemaker, SeriesPistonWavemaker)


Wavemaker = Annotated[
    NoWavemaker
    | PistonWavemaker
    | FlexiblePistonWavemaker
    | SpectrumPistonWavemaker
    | SeriesPistonWavemaker,
    Field(discriminator="kind"),
]
