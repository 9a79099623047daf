"""Compile-time composition of physics terms: a role function dispatched on the term's type.

Each option of a role (kernel, viscosity, wall model, ...) is a ``NamedTuple`` of numbers. A role
is a plain Python stub (e.g. ``kernel_value``) made callable from jitted code by :func:`role`; the
implementation is chosen from the *type* of the term argument when numba compiles the caller. So the
assembled neighbour loop contains only the terms the case uses (a null term compiles to nothing),
their numbers stay run-time arguments, and the loop caches with ``cache=True`` like any other
module-level jitted function: one cached specialisation per combination of term types.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from typing import Any

from numba.extending import overload

# Floating-point licences of the pair loops (not of the term functions they call, which keep
# exact IEEE arithmetic: a kernel's q = r/h must be a true quotient so that W(2h) = 0): fused
# multiply-add, reassociation, reciprocals, approximate functions; about 20 % off the Saville
# rates pass. Not "nnan"/"ninf": a NaN must stay a NaN for the stability monitor to see it.
FAST_MATH = {"contract", "reassoc", "arcp", "nsz", "afn"}


def fast_role(stub: Callable[..., Any]) -> Callable[..., Any]:
    """A :func:`role` whose implementations are compiled with the :data:`FAST_MATH` licences
    (the loops over pairs)."""
    return role(stub, fastmath=FAST_MATH)


def role(stub: Callable[..., Any], fastmath: set[str] | bool = False) -> Callable[..., Any]:
    """Make ``stub`` a role: jitted callers get the implementation registered for the term's type.

    The first argument of a role is always the term. Register implementations with
    ``@stub.implements(TermClass)``; the implementation has the stub's signature. Called from
    plain Python (set-up code, tests, ``NUMBA_DISABLE_JIT=1``) the role runs the same
    implementation, chosen by ``type(term)``.
    """
    implementations: dict[type, Callable[..., Any]] = {}

    def implements(term_class: type) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
        def register(function: Callable[..., Any]) -> Callable[..., Any]:
            implementations[term_class] = function
            return function

        return register

    def select(term, *args):
        term_class = getattr(term, "instance_class", None)
        if term_class not in implementations:
            known = ", ".join(sorted(c.__name__ for c in implementations))
            raise TypeError(f"{stub.__name__}: no implementation for {term}; known: {known}")
        return implementations[term_class]

    @functools.wraps(stub)
    def dispatch(term, *args):
        implementation = implementations.get(type(term))
        if implementation is None:
            known = ", ".join(sorted(c.__name__ for c in implementations))
            raise TypeError(f"{stub.__name__}: no implementation for {term!r}; known: {known}")
        return implementation(term, *args)

    # numba matches the typing function's signature against the implementation's
    select.__signature__ = inspect.signature(stub)
    jit_options = {"cache": True, "fastmath": fastmath}
    if fastmath:
        # a float division is then an instruction, not a branch to a ZeroDivisionError that
        # keeps the pair loops from being vectorised; a zero divisor gives inf or NaN instead,
        # which the stability monitor reports
        jit_options["error_model"] = "numpy"
    overload(dispatch, jit_options=jit_options)(select)
    dispatch.implements = implements
    dispatch.implementations = implementations
    return dispatch
