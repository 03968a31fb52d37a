// Yosys's internal gates (what `abc -g` leaves) to the cells of cells.lib / cells.v.
(* techmap_celltype = "$_NOT_" *)
module _map_not(input A, output Y); INV _TECHMAP_REPLACE_ (.A(A), .Y(Y)); endmodule
(* techmap_celltype = "$_NAND_" *)
module _map_nand(input A, input B, output Y);
    NAND2 _TECHMAP_REPLACE_ (.A(A), .B(B), .Y(Y));
endmodule
(* techmap_celltype = "$_NOR_" *)
module _map_nor(input A, input B, output Y); NOR2 _TECHMAP_REPLACE_ (.A(A), .B(B), .Y(Y)); endmodule
(* techmap_celltype = "$_AND_" *)
module _map_and(input A, input B, output Y); AND2 _TECHMAP_REPLACE_ (.A(A), .B(B), .Y(Y)); endmodule
(* techmap_celltype = "$_XOR_" *)
module _map_xor(input A, input B, output Y); XOR2 _TECHMAP_REPLACE_ (.A(A), .B(B), .Y(Y)); endmodule
(* techmap_celltype = "$_MUX_" *)
module _map_mux(input A, input B, input S, output Y);
    MUX2 _TECHMAP_REPLACE_ (.A(A), .B(B), .S(S), .Y(Y));
endmodule
(* techmap_celltype = "$_AOI4_" *)
module _map_aoi4(input A, input B, input C, input D, output Y);
    AOI22 _TECHMAP_REPLACE_ (.A(A), .B(B), .C(C), .D(D), .Y(Y));
endmodule
