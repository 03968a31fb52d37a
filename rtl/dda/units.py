"""The units of Figure 28 (the DDA, report Section V.3.6) as the gate counts name them: each
module path of the RTL (``rtl/dda/``) and how its cells are counted ("logic": TTL; "shift
register": a MOS part, V.3: "The MOS data memory is a pair of long shift registers ... the
increment generator, whole-word memory is a long shift register"; "check": the simulation's
check port, not counted), and the report's own estimates of the whole machine (V.3)."""

UNITS = {
    "timing": ("Timing (bit and word counters, decoders)", "logic"),
    "arith": ("Arithmetic unit: overflow and zero logic", "logic"),
    "arith.adder1": ("Arithmetic unit: adder/subtractor 1", "logic"),
    "arith.adder2": ("Arithmetic unit: adder/subtractor 2", "logic"),
    "arith.adder3": ("Arithmetic unit: adder/subtractor 3", "logic"),
    "arith.adder4": ("Arithmetic unit: adder/subtractor 4", "logic"),
    "generator": ("Increment generator", "logic"),
    "generator.adder": ("Increment generator: adder", "logic"),
    "generator.comparator": ("Increment generator: comparator", "logic"),
    "generator.whole_words": ("Whole-word memory (shift register)", "shift register"),
    "increments": ("Increment memory", "logic"),
    "io": ("Input/output (A/D words, D/A registers)", "logic"),
    "roms": ("Program and scale-constant memories", "logic"),
    "y_memory": ("Data memory Y (shift register)", "shift register"),
    "r_memory": ("Data memory R (shift register)", "shift register"),
    "check_port": ("Check port (simulation only)", "check"),
    "top": ("Wiring", "logic"),
}

# the Amaranth modules that are MOS shift-register parts, kept whole by the gate flow
MOS_SHIFT_REGISTERS = ("top.y_memory", "top.r_memory", "top.generator.whole_words")

REPORT = {"where": "Section V.3", "weight_lb": 6.0, "power_w": 25.0, "price_usd": 4000}
