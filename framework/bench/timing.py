"""The benchmark's frame timer: framework/frame_timer.py, which the method chooser
(framework/accuracy.py) shares without importing the benchmark."""
from ..frame_timer import (SOFTWARE_RENDERERS, FrameTimer, FrameTimes, Job, is_software_renderer,
                           repeat_frame_passes)

__all__ = ["SOFTWARE_RENDERERS", "FrameTimer", "FrameTimes", "Job", "is_software_renderer",
           "repeat_frame_passes"]
