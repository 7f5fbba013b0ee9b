# dem: the particle engine (see issue 3). Targets are added here.
add_subdirectory(scene)
