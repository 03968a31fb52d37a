// Behaviour of the cells of rtl/synth/cells.lib (7400-series TTL gates and flip-flops, 1969) for
// simulating the netlist that `alpha69 gates` writes. One module per cell; the part each cell
// stands for is in rtl/synth/parts.py. JKFF (SN74107) is part of the library but the mapping does
// not use it: Yosys maps every register to D flip-flops (see docs/gates.md).
module INV(input A, output Y);                      assign Y = ~A;                   endmodule
module NAND2(input A, input B, output Y);           assign Y = ~(A & B);             endmodule
module NOR2(input A, input B, output Y);            assign Y = ~(A | B);             endmodule
module AND2(input A, input B, output Y);            assign Y = A & B;                endmodule
module NAND3(input A, input B, input C, output Y);  assign Y = ~(A & B & C);         endmodule
module NAND4(input A, input B, input C, input D, output Y);
    assign Y = ~(A & B & C & D);
endmodule
module AOI22(input A, input B, input C, input D, output Y);
    assign Y = ~((A & B) | (C & D));
endmodule
module XOR2(input A, input B, output Y);            assign Y = A ^ B;                endmodule
module MUX2(input A, input B, input S, output Y);   assign Y = S ? B : A;            endmodule
module DFF(input C, input D, output reg Q);
    always @(posedge C) Q <= D;
endmodule
module JKFF(input C, input J, input K, output reg Q);
    always @(posedge C) Q <= (J & ~Q) | (~K & Q);
endmodule
