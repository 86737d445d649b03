"""The Spar console: the ``spar`` command line and (from the console issue on) the FastAPI app,
robot loop, safety gate, WebSockets, Viser scene and recordings. It drives ``sim`` and
``hardware_bridge``; neither imports it.
"""
