import pytest

from framework.gl_context import create_context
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
