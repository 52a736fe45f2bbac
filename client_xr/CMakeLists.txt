# The VR side: a headless OpenXR runtime (for machines without a headset, and for tests).
add_subdirectory(runtime)
