# mhg-desktop (GLFW + Vulkan) arrives with the desktop-client issue; it will link
# common/render and common/net. Nothing is built here yet.
