"""The units of Figure 29 (the whole-number computer, report Section V.4.3) as the gate counts
name them: each module path of the RTL (``rtl/wnc/``) and how its cells are counted ("logic":
TTL), and the report's own estimates of the whole machine (Table II and V.4)."""

UNITS = {
    "timing": ("Timing counters", "logic"),
    "rtc": ("Real-time clock (20 ms interrupt)", "logic"),
    "sequencer": ("Sequencer", "logic"),
    "pc": ("Program counter", "logic"),
    "ir": ("Instruction register", "logic"),
    "index": ("Index register", "logic"),
    "index.adder": ("Index adder", "logic"),
    "operand": ("Operand transfer gates", "logic"),
    "arith": ("Arithmetic control", "logic"),
    "arith.acc": ("Accumulator", "logic"),
    "arith.mq": ("M-Q register", "logic"),
    "arith.adder": ("Serial adder", "logic"),
    "arith.div": ("Divide logic", "logic"),
    "rom": ("Program memory (read-only)", "logic"),
    "scratchpad": ("Scratchpad memory", "logic"),
    "io": ("Input/output", "logic"),
    "top": ("Wiring", "logic"),
}

REPORT = {"where": "Table II and V.4", "weight_lb": 4.5, "power_w": 20.0, "price_usd": 3000}
