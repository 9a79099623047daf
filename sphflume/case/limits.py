"""What a case asks of its waves: limits that refuse a case, and notes that warn.

A regular wave of height H and period T made at the paddle in water of depth d cannot be
higher than the water is deep, nor steeper than the limit at which it breaks, which Miche
(1944) gives for any depth as

    H / L <= 0.142 tanh(k d),     L = 2 pi / k from the linear dispersion relation,

(0.142 = 1/7 in deep water; H/d about 0.88 in shallow water). A case beyond either is refused.
Within them, a few numbers say which wave the case will actually get: the ratio H/d, the
steepness H/L against Miche's limit, and the Ursell number

    U = H L^2 / d^3

(Ursell 1953), which measures the non-linearity of a long wave: below about 26 Stokes' theory
applies and first-order (linear) generation makes the target wave; beyond it the wave is
cnoidal, and a first-order piston makes a wave with spurious free harmonics instead (Hedges
1995 for the boundary; Madsen 1971 for the free harmonics). These are warnings: a user may mean
them.

References
----------
Miche, R. (1944). Mouvements ondulatoires de la mer en profondeur constante ou decroissante.
Annales des Ponts et Chaussees 114.
Ursell, F. (1953). The long-wave paradox in the theory of gravity waves. Proc. Cambridge
Philosophical Society 49, 685-694.
Hedges, T. S. (1995). Regions of validity of analytical wave theories. Proc. ICE Water,
Maritime and Energy 112, 111-114.
Madsen, O. S. (1971). On the generation of long waves. J. Geophysical Research 76, 8672-8683.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sphflume.wavemaker.theory import bound_second_harmonic, second_order_displacement

MICHE_COEFFICIENT = 0.142
STOKES_URSELL_LIMIT = 26.0
STEEP_FRACTION_OF_MICHE = 0.8  # warn from this fraction of the breaking steepness on
STEEP_HEIGHT_OVER_DEPTH = 0.3  # and from this H/d on (second-order effects at the paddle)


@dataclass(frozen=True)
class WaveNumbers:
    """The regular wave a case asks for at the paddle (for an irregular sea, ``irregular``:
    its Hm0 and Tp taken as a regular wave's H and T)."""

    height: float  # H (m)
    period: float  # T (s)
    depth: float  # d at the paddle (m)
    wavelength: float  # L (m), linear dispersion
    stroke: float | None  # full piston stroke S (m), None for a flexible piston
    order: int = 1  # of the paddle motion (wavemaker.order)
    irregular: bool = False

    @property
    def k_d(self) -> float:
        return 2.0 * math.pi / self.wavelength * self.depth

    @property
    def height_over_depth(self) -> float:
        return self.height / self.depth

    @property
    def steepness(self) -> float:
        return self.height / self.wavelength

    @property
    def breaking_steepness(self) -> float:
        """Miche's limit of H/L at this depth."""
        return MICHE_COEFFICIENT * math.tanh(self.k_d)

    @property
    def ursell(self) -> float:
        return self.height * self.wavelength**2 / self.depth**3

    @property
    def theory(self) -> str:
        d_over_l = self.depth / self.wavelength
        depth_class = (
            "deep water"
            if d_over_l > 0.5
            else "shallow water"
            if d_over_l < 0.05
            else "intermediate depth"
        )
        if self.ursell < STOKES_URSELL_LIMIT:
            return f"Stokes (linear to 2nd order), {depth_class}"
        return f"cnoidal (Ursell number above {STOKES_URSELL_LIMIT:g}), {depth_class}"


def refusals(waves: WaveNumbers) -> list[str]:
    """Why this wave cannot be made at the paddle (empty when it can)."""
    reasons = []
    if not waves.height < waves.depth:
        reasons.append(
            f"below the still-water depth at the paddle, {waves.depth:.4g} m "
            "(a wave cannot be higher than the water is deep)"
        )
    limit = waves.breaking_steepness * waves.wavelength
    if waves.height < waves.depth and not waves.height <= limit:
        reasons.append(
            f"at most {limit:.4g} m: steeper waves break at the paddle (Miche: H/L <= "
            f"{MICHE_COEFFICIENT} tanh(kd) = {waves.breaking_steepness:.4g} for L = "
            f"{waves.wavelength:.4g} m in {waves.depth:.4g} m of water; here H/L = "
            f"{waves.steepness:.4g})"
        )
    return reasons


def order_refusal(waves: WaveNumbers) -> str | None:
    """Why second-order generation cannot be asked for this wave (None when it can): Madsen's
    correction is second-order Stokes theory, which holds below the Ursell number of about
    8 pi^2 / 3 = 26; beyond it the correction grows as 1/(kd)^3 and makes a worse wave than
    none."""
    if waves.order == 2 and waves.ursell >= STOKES_URSELL_LIMIT:
        return (
            f"1 for this wave: second-order generation (Madsen 1971) holds for Stokes waves, "
            f"Ursell number H L^2/d^3 below {STOKES_URSELL_LIMIT:g}, and this wave's is "
            f"{waves.ursell:.3g} (a cnoidal wave)"
        )
    return None


def notes(waves: WaveNumbers) -> tuple[list[str], list[str]]:
    """(facts, warnings) about the wave: what validate and run report before a run."""
    facts = [
        f"H = {waves.height:.4g} m, T = {waves.period:.4g} s, d = {waves.depth:.4g} m at the "
        f"paddle: L = {waves.wavelength:.4g} m, kd = {waves.k_d:.3g}",
        f"H/d = {waves.height_over_depth:.3g}, H/L = {waves.steepness:.3g} "
        f"({waves.steepness / waves.breaking_steepness:.0%} of Miche's breaking limit), "
        f"Ursell number H L^2/d^3 = {waves.ursell:.3g}: {waves.theory}",
    ]
    if waves.stroke is not None:
        facts.append(f"piston stroke needed (Biesel, first order): S = {waves.stroke:.4g} m")
    if waves.order == 2:
        k = 2.0 * math.pi / waves.wavelength
        facts.append(
            "second order (Madsen 1971): the paddle adds a2 sin(2 omega t), a2 = "
            f"{second_order_displacement(waves.height, k, waves.depth):.4g} m; the bound "
            f"harmonic is {bound_second_harmonic(waves.height, k, waves.depth):.3g} m"
        )
    warnings = []
    if waves.steepness > STEEP_FRACTION_OF_MICHE * waves.breaking_steepness:
        warnings.append(
            f"the wave is {waves.steepness / waves.breaking_steepness:.0%} of Miche's breaking "
            "steepness at the paddle: it may break before it leaves the wavemaker"
        )
    if waves.height_over_depth > STEEP_HEIGHT_OVER_DEPTH and waves.order == 1:
        warnings.append(
            f"H/d = {waves.height_over_depth:.2g} is large for first-order generation: expect "
            "spurious free second harmonics and a wave that changes form along the flume "
            + (
                "(a sea is made to first order only)"
                if waves.irregular
                else "(wavemaker.order = 2 cancels them)"
            )
        )
    if waves.ursell >= STOKES_URSELL_LIMIT:
        warnings.append(
            f"Ursell number {waves.ursell:.3g} >= {STOKES_URSELL_LIMIT:g}: the wave is cnoidal, "
            "and a first-order (Biesel) piston does not make its shape"
        )
    return facts, warnings
