; poly.s -- polynomial evaluation by Horner's rule, using the index register in a loop.
;
;   p(a) = c0 + c1*a + c2*a^2 + c3*a^3 + c4*a^4        (a and p fractions in [-1, 1))
;
; The coefficients are ROM constants (two ROM words each, W5), highest degree first, read with
; indexed extended addressing: "ADD coef,X" adds the constant at ROM address coef + X. X steps by
; 2 because every constant takes two ROM words.

        .input  ALPHA, 1            ; A/D word: the argument a (scale 2^-15)
        .output P, 2                ; D/A word: p(a)
        .var    acc                 ; the running Horner value

        .equ    DEGREE, 4
        .equ    STEP, 2             ; ROM words per constant

start:  LOAD    coef                ; acc <- c4 (extended: coef is a ROM label)
        STORE   acc
        LOAD    step                ; X <- 2: the next coefficient, c3
        STORE   INDEX
loop:   LOAD    acc
        MUL     ALPHA               ; A <- acc * a (fractional product, W7)
        ADD     coef,X              ; A <- A + c[k]: ROM[coef + X]
        STORE   acc
        LOAD    INDEX               ; X <- X + 2
        ADD     step
        STORE   INDEX
        SUB     xend                ; more coefficients while X < 2 * (DEGREE + 1)
        JN      loop
        LOAD    acc
        STORE   P
idle:   JMP     idle                ; wait for the 20 ms interrupt (restart at 0)

; --- constants ----------------------------------------------------------------------------------
coef:   .fix    -0.05, 15           ; c4
        .fix    0.1, 15             ; c3
        .fix    -0.25, 15           ; c2
        .fix    0.6, 15             ; c1
        .fix    0.05, 15            ; c0
step:   .int    STEP
xend:   .int    STEP * (DEGREE + 1)
