"""Sessions: ``nox -s tests``, ``nox -s lint``, ``nox -s report``, ``nox -s bench``."""

import nox

nox.options.reuse_existing_virtualenvs = True
nox.options.sessions = ["lint", "tests"]
PYTHON = None  # the interpreter nox runs on (3.11+)


@nox.session(python=PYTHON, reuse_venv=True)
def tests(session: nox.Session) -> None:
    """The test suite (pass pytest arguments after ``--``)."""
    session.install("-e", ".[test,report]")
    session.run("pytest", *session.posargs)


@nox.session(python=PYTHON, reuse_venv=True)
def lint(session: nox.Session) -> None:
    """ruff lint and format check."""
    session.install("ruff")
    session.run("ruff", "check", ".")
    session.run("ruff", "format", "--check", ".")
