"""Every public callable documents its parameters and what it returns (numpydoc validation, issue 14 item 6)."""

import inspect
import warnings

import pytest
from numpydoc.validate import validate

import lmirobust as lr

#: enforced numpydoc codes: no docstring (GL08), no summary (SS01), a parameter undocumented (PR01) or
#: documented but absent (PR02), no Returns section (RT01)
REQUIRED = ("GL08", "SS01", "PR01", "PR02", "RT01")

FUNCTIONS = [name for name in lr.__all__ if inspect.isfunction(getattr(lr, name))]


def _errors(obj):
    path = f"{obj.__module__}.{obj.__qualname__}"       # the defining module: lmirobust.ncf is also a function
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)      # numpydoc's notes on section titles it does not know
        report = validate(path)
    return [(code, message) for code, message in report["errors"] if code in REQUIRED]


@pytest.mark.parametrize("name", FUNCTIONS)
def test_public_function_documents_parameters_and_returns(name):
    errors = _errors(getattr(lr, name))
    assert not errors, errors


def test_the_check_sees_the_public_functions_and_fails_on_a_bad_one():
    assert len(FUNCTIONS) > 40 and len(METHODS) > 10
    codes = {code for code, _ in _errors(_undocumented)}
    assert {"PR01", "RT01"} <= codes


def _undocumented(x, y=1):
    """A summary line only."""
    return x + y


METHODS = [(name, attr) for name in lr.__all__ if inspect.isclass(getattr(lr, name))
           and not issubclass(getattr(lr, name), (Exception, Warning))
           for attr, value in vars(getattr(lr, name)).items() if not attr.startswith("_") and inspect.isfunction(value)]


@pytest.mark.parametrize("name, attr", METHODS, ids=[f"{n}.{a}" for n, a in METHODS])
def test_public_method_documents_parameters_and_returns(name, attr):
    errors = _errors(getattr(getattr(lr, name), attr))
    assert not errors, errors
