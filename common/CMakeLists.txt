# Libraries shared by the server and the clients. No LibTorch here.
add_subdirectory(math)
add_subdirectory(scene)
add_subdirectory(hierarchy)
add_subdirectory(bundle)
add_subdirectory(splat)
add_subdirectory(synth)
add_subdirectory(net)
