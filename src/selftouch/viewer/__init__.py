"""Pictures and videos of the body: ``selftouch show``, ``replay`` and ``view``.

:mod:`~selftouch.viewer.show` (the picture after one movement), :mod:`~selftouch.viewer.replay`
(what to replay of a trial, read from its saved results, never from a learner),
:mod:`~selftouch.viewer.video` (executing and drawing movements into a GIF or MP4) and
:mod:`~selftouch.viewer.interactive` (MuJoCo's interactive viewer). They draw with the body's
renderer, :mod:`selftouch.simulation.render`, which the Gymnasium env's ``render()`` shares. The
command line (``selftouch.cli``) parses the options; nothing here imports it.
"""
