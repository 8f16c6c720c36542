import pytest

from framework.gl_context import create_context, make_current
from framework.renderer import Renderer


@pytest.fixture(scope="session")
def ctx():
    context = create_context()
    yield context
    context.release()


@pytest.fixture(scope="session")
def solution_renderer(ctx):
    """Renders with the reference solutions."""
    return Renderer(ctx)


@pytest.fixture(autouse=True)
def session_context_current(request):
    """Tests that use the session's context get it current: commands under test make and
    release contexts of their own."""
    if {"ctx", "solution_renderer"} & set(request.fixturenames):
        make_current(request.getfixturevalue("ctx"))
