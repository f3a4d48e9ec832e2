# Stage libraries, stacked in dependency order (each may use only those above it; docs/architecture.md):
# util → color → svg → camera → lift → render → import → segment → vectorize → lines → refine
#   → pipeline → eval → edit → exe, api
# (batch, beside them on util only, drives svg360 run in child processes; serve, on batch, svg
# and color, is the web app whose children run svg360 run and svg360 edit)
add_subdirectory(util)
add_subdirectory(color)
add_subdirectory(svg)
add_subdirectory(camera)
add_subdirectory(lift)
add_subdirectory(render)
add_subdirectory(import)
add_subdirectory(segment)
add_subdirectory(vectorize)
add_subdirectory(lines)
add_subdirectory(refine)
add_subdirectory(pipeline)
add_subdirectory(eval)
add_subdirectory(edit)
add_subdirectory(batch)
add_subdirectory(serve)
add_subdirectory(exe)
add_subdirectory(api)
add_subdirectory(python)
