"""``fuzzyc serve``: a designer for ``.fz`` rule bases in the browser.

``files`` decides which files the server may read and write (only those it was given),
``views`` turns a text into the JSON the page draws (diagnostics, curves, surface, probe), and
``app`` joins them into a Starlette ASGI app whose page and editor bundle are package data in
``static/`` (built from ``web/``; no network at run time). Starlette and uvicorn are the
``[serve]`` extra.
"""
