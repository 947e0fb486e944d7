"""The kiosk app (``sketchmo gui``): Dear ImGui via imgui-bundle, OpenGL skeletons.

One typed state, one small function per panel. :mod:`.state` holds the
:class:`~.state.AppState`, made of small parts: the sketching session and its stroke-log
recording (:mod:`.session`), the library and its loading worker (:mod:`.library`), what
was read and found per posture (:mod:`.posture_search`, with :mod:`.readout`, the GUI's
summary of a labelled posture), the motions found, playing and exported (:mod:`.motions`)
and the screen report (:mod:`.screen`); settings come from ``[gui]`` (:mod:`.settings`).
Each panel -- :mod:`.canvas`, :mod:`.strip`, :mod:`.candidates`, :mod:`.result`,
:mod:`.library_panel`, :mod:`.status` -- is a ``gui(state)`` that draws from it and
records intents (:mod:`.intents`, one frozen dataclass each) the state applies after the
frame; every edit takes the single event path, core's posture editor. :mod:`.jobs`,
:mod:`.banner`, :mod:`.playback` and :mod:`.palette` (every colour) are the pieces the
parts are made of, :mod:`.render` the OpenGL renderer (arrays in, textures out),
:mod:`.replay` and :mod:`.screenshot` the headless test hooks and :mod:`.main` the run
loop. Only this package imports imgui / OpenGL; ``core`` never does.
"""
