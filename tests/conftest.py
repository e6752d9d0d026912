import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("RERUN", "off")
os.environ.setdefault("MPLBACKEND", "Agg")

import pytest


@pytest.fixture
def sdl():
    """A fresh SDL event queue and joystick subsystem per test (SDL is process-global)."""
    import pygame
    pygame.display.init()
    pygame.joystick.init()
    pygame.event.clear()
    yield
    pygame.joystick.quit()
    pygame.display.quit()
