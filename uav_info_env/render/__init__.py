"""What users see: top-down frames (``top_down``, ``scene``), videos and recording wrappers
(``video``, ``video_wrappers``, ``recording``), episode recordings (``episode_recording``), the
3-D replay (``replay3d``), the human window (``window``), plots (``plotting``) and headless
Chromium for the replay's screenshots (``headless_chromium``).

Layering: may import ``_core``, ``errors``, ``layout`` and ``optional``; never ``envs``, ``policies`` or
``train`` (the env hands a renderer its scene, not itself).
"""
