# mhg-xr (OpenXR + Vulkan) and the headless OpenXR runtime used to test it arrive with the
# VR-client issue. Nothing is built here yet.
