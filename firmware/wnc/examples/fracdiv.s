; fracdiv.s -- fractional multiply and divide, and a subroutine called through a return address.
;
; Words are fractions in [-1, 1) with 15 fraction bits (scale 2^-15).
;   PROD  = a * b                    MUL: the high half of the product, at the same scale (W7)
;   QUOT  = (a * b) / 0.75           DIV: trunc(A * 2^15 / D), saturated when |A| >= |D| (W8)
;   QPI   = QUOT * pi/4 / 4          a ROM constant at 15 fraction bits, then SR 2 (a scaling shift)

        .input  A_IN, 1
        .input  B_IN, 2
        .output PROD, 3
        .output QUOT, 4
        .output QPI, 5
        .var    link                ; return address for the subroutine

start:  LOAD    A_IN
        MUL     B_IN                ; A <- a * b
        STORE   PROD
        DIV     c075                ; A <- (a * b) / 0.75
        STORE   QUOT
        LOAD    ret1                ; call scale_pi: link <- return address,
        STORE   link
        LOAD    QUOT                ; A <- the argument,
        JMP     scale_pi            ; jump
back1:  STORE   QPI
idle:   JMP     idle                ; wait for the 20 ms interrupt

; scale_pi: A <- A * pi/4 / 4. Returns through the scratchpad word link (an indirect jump).
scale_pi:
        MUL     pi4                 ; MUL takes the multiplier from A, the multiplicand from ROM
        SR      2                   ; / 4: arithmetic shift right, sign extended
        JMP     link                ; return: jump to the address held in link

c075:   .fix    0.75, 15
pi4:    .fix    3.14159265358979 / 4, 15
ret1:   .addr   back1
