"""The kiosk app (``sketchmo gui``): Dear ImGui via imgui-bundle, OpenGL skeletons.

One typed state, one small function per panel: :mod:`.state` holds the
:class:`~.state.AppState` (settings from ``[gui]``, the session, what was read and found
per posture, the library, the motion results, the screen report) and the single event
path; each panel -- :mod:`.canvas`, :mod:`.strip`, :mod:`.candidates`, :mod:`.result`,
:mod:`.library_panel`, :mod:`.status` -- is a ``gui(state)`` that draws from it and
records intents the state applies after the frame. :mod:`.readout` is the GUI's summary of
a labelled posture, :mod:`.session` is core's posture editor, :mod:`.jobs`,
:mod:`.banner`, :mod:`.playback` and :mod:`.palette` (every colour) are the pieces the
state is made of, :mod:`.render` the OpenGL renderer (arrays in, textures out),
:mod:`.replay` and :mod:`.screenshot` the headless test hooks and :mod:`.main` the run
loop. Only this package imports imgui / OpenGL; ``core`` never does.
"""
