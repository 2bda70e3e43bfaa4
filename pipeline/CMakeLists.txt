add_subdirectory(io)
add_subdirectory(pairing)
add_subdirectory(pose)
add_subdirectory(segmentation)
