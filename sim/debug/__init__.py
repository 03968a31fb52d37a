"""The debugger of either machine (report Section V: the WNC of V.4, the DDA of V.3), with the
habits of gdb, on any engine that has a stepping session (``sim.session``): ``program`` (what it
knows of the program: names, source lines, scales), ``commands`` (the commands), ``views`` (how
it shows the machine), ``shell`` (the prompt, history, completion and ``-x`` scripts).
``alpha69 debug`` (``cli/debug.py``); docs/debug.md.
"""
