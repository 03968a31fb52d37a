"""The digital differential analyzer (report Section V.3): its semantics defined once
(``tables``), the bit-exact golden model (``golden``) and its vectorised twin (``vector``)."""
