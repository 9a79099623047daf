"""The writers of this repository's validation and benchmark pages, one module per page: each
runs what its page needs (into the checkout's runs/ folder, a few runs at a time through
:mod:`sphflume.studies.campaign`) and writes the page from the runs' folders and the kept
records. ``scripts/<name>.py`` is each one's entry point.

They read and write a source checkout of sphflume (:data:`REPOSITORY`: cases/, docs/, runs/),
not an installed package's files.
"""

from pathlib import Path

REPOSITORY = Path(__file__).resolve().parents[3]
"""The checkout this package is in (its pages, cases and runs folders)."""
