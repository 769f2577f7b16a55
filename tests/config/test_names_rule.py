"""The names rule: a study name (it names files and wildcards) is matched whole, so a trailing
newline or any control character is refused, naming the key."""

import pytest

from cradle.config.study import load_studies
from cradle.errors import CradleInputError

STUDY = {"cases": ["hmu_cs_tk"], "models": ["current"], "velocity_m_s": [1.0]}


@pytest.mark.parametrize("name", ["nl\n", "nl\r\n", "a\x00b", "tab\tname", "bell\x07", "\nlead", "x\x1b[0m"])
def test_a_study_name_with_a_control_character_is_refused(name):
    with pytest.raises(CradleInputError) as exc:
        load_studies({"studies": {name: STUDY}})
    assert f"studies.{name}" in str(exc.value)


def test_a_plain_study_name_is_accepted():
    assert list(load_studies({"studies": {"nl": STUDY}}).studies) == ["nl"]
