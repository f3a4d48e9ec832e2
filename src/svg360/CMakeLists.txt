# Stage libraries, stacked in dependency order (each may use only those above it):
# util → color → svg → camera → lift → render → vectorize → refine → pipeline → exe
add_subdirectory(util)
add_subdirectory(color)
add_subdirectory(svg)
add_subdirectory(camera)
add_subdirectory(lift)
add_subdirectory(render)
add_subdirectory(vectorize)
add_subdirectory(refine)
add_subdirectory(eval)
add_subdirectory(pipeline)
add_subdirectory(edit)
add_subdirectory(exe)
