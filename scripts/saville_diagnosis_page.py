"""The diagnosis of Saville configuration 1 against DualSPHysics: tables from the runs of
``scripts/saville_diagnosis.py``, written to ``cases/saville/DIAGNOSIS.md``.

The logic is :mod:`sphflume.studies.pages.saville_diagnosis_page`; this file is its entry point.
"""

from sphflume.studies.pages.saville_diagnosis_page import main

if __name__ == "__main__":
    main()
