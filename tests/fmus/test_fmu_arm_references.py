"""The arm FMUs' reference runs (fmus/references.py) against their stored CSVs, and their
readmes against their specs (the lock FMUs' tests, for the arm models)."""

import pytest
import test_fmu_references as ref

ARM = ["arm_plant", "arm_controller"]


@pytest.mark.parametrize("name", ARM)
def test_reference_csv_is_reproduced(arm_fmu_paths, name):
    ref.test_reference_csv_is_reproduced(arm_fmu_paths, name)


@pytest.mark.parametrize("name", ARM)
def test_readme_lists_every_variable(name):
    ref.test_readme_lists_every_variable(name)
