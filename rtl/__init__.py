"""The machines of AFFDL-TR-69-93 Section V in Amaranth HDL, bit-serial as the report builds them.

- ``alpha69.rtl.wnc``: the whole-number computer (Section V.4, Figure 29), component ``WNC``.
- ``alpha69.rtl.export``: Verilog export for Verilator.
"""
