"""What every section of the case schema is built from: the base section (unknown keys rejected) and
strict number types (a TOML number must be written as one).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, Strict

# Strict: TOML values are typed, so a number must be written as one (not `true` or "0.1");
# an int is still a valid float.
Real = Annotated[float, Strict()]


Whole = Annotated[int, Strict()]


PositiveFloat = Annotated[float, Strict(), Field(gt=0.0, allow_inf_nan=False)]


NonNegativeFloat = Annotated[float, Strict(), Field(ge=0.0, allow_inf_nan=False)]


FiniteFloat = Annotated[float, Strict(), Field(allow_inf_nan=False)]


class Section(BaseModel):
    """A case-file table: unknown keys are errors, values are validated on assignment too."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)
