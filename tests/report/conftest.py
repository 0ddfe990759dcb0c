"""The report's tests share one quick report: `flipwalker report --quick --json --html DIR`, run once."""

import json

import pytest
from typer.testing import CliRunner

from flipwalker.cli import app


@pytest.fixture(scope="session")
def quick_page(tmp_path_factory):
    """(DIR, the report's JSON) of one quick run that also wrote the page into DIR."""
    folder = tmp_path_factory.mktemp("page")
    result = CliRunner().invoke(app, ["report", "--quick", "--json", "--html", str(folder)])
    assert result.exit_code == 0, result.output
    return folder, json.loads(result.stdout)


@pytest.fixture(scope="session")
def quick(quick_page):
    return quick_page[1]
