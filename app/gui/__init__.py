"""The kiosk app (``sketchmo gui``): Dear ImGui via imgui-bundle, OpenGL skeletons.

Modules, one per screen part: :mod:`.canvas` (drawing), :mod:`.strip` (key postures),
:mod:`.candidates` (candidate grid), :mod:`.result` (sequence results, 3D playback,
export), :mod:`.library_panel`, :mod:`.status`; :mod:`.state` holds the app state and the
single event path, :mod:`.session` the posture editing, :mod:`.render` the OpenGL
skeleton renderer, :mod:`.replay` and :mod:`.screenshot` the headless test hooks and
:mod:`.main` the run loop. Only this package imports imgui / OpenGL; ``core`` never does.
"""
