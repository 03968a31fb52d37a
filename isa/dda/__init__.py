"""The digital differential analyzer (report Section V.3): its parameters (``params``: word
length and units, the report's machine by default), its semantics defined once (``tables``),
the bit-exact golden model (``golden``) and its vectorised twin (``vector``)."""
