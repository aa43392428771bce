"""The docs' reference tables are the code's (drake_flex.app.doc_tables):
each generated block of a page equals what the code makes now, so a new
kind, flag or scenario key that is not in the docs fails here
(``python scripts/doc_tables.py`` rewrites them)."""

from pathlib import Path

import pytest

from drake_flex.app import doc_tables

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.mark.parametrize("name", sorted(doc_tables.TABLES))
def test_the_generated_table_is_current(name):
    text = (DOCS / doc_tables.PAGES[name]).read_text()
    assert doc_tables.current(text, name) == doc_tables.TABLES[name](), \
        f"docs/{doc_tables.PAGES[name]} is stale: python " \
        "scripts/doc_tables.py"


def test_a_new_law_shows_in_the_tables(monkeypatch):
    from drake_flex import kinds

    kinds.load()
    law = kinds.laws()["pd"]
    import dataclasses

    extra = dataclasses.replace(law, name="zz_test_law",
                                description="a law added by a package")
    monkeypatch.setitem(kinds._LAWS, "zz_test_law", extra)
    text = (DOCS / "cli.md").read_text()
    assert "zz_test_law" in doc_tables.kinds_table()
    assert doc_tables.current(text, "kinds") != doc_tables.kinds_table()
