; alpha.s -- the high-accuracy angle-of-attack program of AFFDL-TR-69-93, Figure 23,
; for the whole-number computer of Section V.4 (256 x 10-bit ROM, 31 x 16-bit scratchpad).
;
; Every 20 ms the real-time interrupt restarts this program at address 0 (4.3.2). One frame:
;   1. airspeed rate by pseudo-differentiation (lead-lag, IV.4.3) and
;      K = Vdot/g + hdot/V, the right-hand side of Method II (eq. 33 / 70)
;   2. the Mach polynomials c0(M), c1(M), cde(M) of the C_z model (alpha69 fit): a quadratic
;      in u on each side of a split Mach, the side picked by the sign of u
;   3. the Z-thrust polynomial (V.1.3) and the measured C_z = (W Az - Z_T)/(q S)
;   4. unless |Az| is small (V.1.2-1.3): inertial alpha_i by Method II with the beta terms dropped
;      and cos a = 1 - a^2/2, sin a = a - a^3/6 (V.1.3), one chord-Newton step a frame; then the
;      weight (mass) from the Z-force equation at alpha_i, heavily filtered (tau = 180 s)
;   5. true alpha from Method III (eq. 36) with the estimated weight: invert
;      C_z = B0 + B1 s(alpha), B0 = c0 + cde de + F0 df, B1 = c1 + F1 df
;   6. idle until the interrupt.
; Scales of every word are in docs/firmware.md; a word x/FS is the fraction x/FS * 2^15.
;
; No silent overflow: every ADD and SUB below adds words whose ranges cannot reach a wrap for any
; A/D word, either by the fixed scales here or by bounds `alpha69 fit` checks on the aircraft's
; constants (firmware/fit.py, LIMITS); every quantity that could leave its range is saturated by
; a Divide (the one order that saturates, W8): a DIV by 1/2 or 1/4 of a value kept at half or a
; quarter scale gives it back at full scale, clamped to [-1, 1). The comments say which.

; --- A/D input words (4.3.5), written by the I/O unit; FS = full scale, in the channel's units
        .input  AZ, 1           ; Az_cg, specific force          FS 8 g
        .input  AX, 2           ; Ax_cg                          FS 4 g
        .input  VT, 3           ; true airspeed V_a              FS 4096 ft/s
        .input  HD, 4           ; altitude rate                  FS 4096 ft/s
        .input  MA, 5           ; Mach number                    FS 4
        .input  QB, 6           ; dynamic pressure               FS 4096 lb/ft^2
        .input  DE, 7           ; elevator position              FS 1 rad
        .input  DF, 8           ; flap position                  FS DF_FS (the flap travel)
        .input  TH, 9           ; throttle position              FS 1
; --- D/A output words, read by the I/O unit
        .output ALPHA, 10       ; true alpha (Method III)        FS 0.5 rad
        .output ALPHAI, 11      ; inertial alpha_i (Method II)   FS 0.5 rad
        .output WT, 12          ; weight estimate, high word     FS WT_FS lb (chosen by the fit)
                                ; (preset at power-up: the initial condition of IV.4.8)
        .equ    AZ_FS, 8.0
        .equ    AX_FS, 4.0
        .equ    VT_FS, 4096.0
        .equ    HD_FS, 4096.0
        .equ    MA_FS, 4.0
        .equ    QB_FS, 4096.0
        .equ    DE_FS, 1.0
        .equ    TH_FS, 1.0
        .equ    ALPHA_FS, 0.5
        .equ    ALPHAI_FS, 0.5

; --- state kept from frame to frame
        .reg    VP, 13          ; airspeed of the last frame, halved (preset at power-up)
        .var    VD              ; filtered airspeed rate, |VD| < 0.79      FS 4 g
        .var    WL              ; weight, low part: 2^-7 LSB steps, -64..63
; --- this frame
        .var    KH              ; K/2 = (Vdot/g + hdot/V)/2, |KH| < 0.26   FS 8 g
        .var    U               ; Mach variable u = (M - Ms)/Mr, saturated FS 1
        .var    COEF, 5         ; c0, (t), c1, (t), cde: every other word  FS CZ_FS
        .equ    C0, COEF
        .equ    C1, COEF + 2
        .equ    CDE, COEF + 4
        .equ    T1, COEF + 1    ; temporaries in the table's gaps
        .equ    T2, COEF + 3
        .var    B0              ; c0 + cde de + F0 df, |B0| < 1/2 (fit)    FS CZ_FS
        .var    B0H             ; B0/2, for the weight path                FS CZ_FS
        .var    B1              ; c1 + F1 df (per 0.5 rad of s), |B1| < 1/2 FS CZ_FS
        .var    DEN             ; q, or 16 q below 256 lb/ft^2             FS 4096 lb/ft^2
        .var    CZW             ; (W Az - Z_T)/(q S), |CZW| < 1/2          FS CZ_FS
        .var    ZT              ; Z thrust, |ZT| < 1/4 (fit)               FS 8 WT_FS lb
        .var    HALF            ; 1/2, copied from ROM each frame: a one-word operand

; --- 1. airspeed rate and K --------------------------------------------------------------------
start:  LOAD    VD              ; VD <- (1 - T/tau) VD + sat((V - Vp)/2 / 8)/16: the lead-lag
        MUL     K_LAG           ; s/(tau s + 1) on V, tau = 0.249 s. The input is at most 1/16
        STORE   T1              ; and T/tau > 1/16 x 1/0.79, so |VD| < 0.79 (3.1 g) for any
        LOAD    VT              ; airspeed words
        SR      1               ; halves: V/2 - Vp/2 cannot wrap
        STORE   T2
        SUB     VP
        DIV     K_DV            ; 4096 (V - Vp)/2, saturated: 8 steps of V/2 a frame, 3.1 g
        SR      4               ; exact: 256 (V - Vp)/2 = (T/tau) x rate at FS 4 g
        ADD     T1
        STORE   VD
        SR      2               ; Vdot/g at FS 16 g: (Vdot/g)/2 at FS 8 g
        STORE   KH
        LOAD    T2
        STORE   VP
        LOAD    HD              ; hdot / V = sin(gamma), both at FS 4096 ft/s (saturated)
        DIV     VT
        SR      4               ; sin(gamma)/16: (g hdot/V in g)/2 at FS 8 g
        ADD     KH              ; |KH| < 0.79/4 + 1/16
        STORE   KH              ; K/2

; --- 2. Mach polynomials: a quadratic in u on each side of the split Mach (alpha69 fit) ------
        LOAD    MA              ; u = (M/8 - Ms/8) / (Mr/8): halves cannot wrap, and the Divide
        SR      1               ; holds u at +-1 beyond the fitted Mach range
        SUB     K_MC
        DIV     K_MR
        STORE   U
        SR      15              ; X <- 0 for u >= 0, -1 for u < 0 ...
        STORE   INDEX
        LOAD    XT + 1,X        ; ... picks X_SUP or X_SUB: the table of that side
        STORE   INDEX
cloop:  LOAD    CZ_M2 - X_SUB,X ; rows c0, c1, cde at X = X0, X0 + 2, X0 + 4; every partial
        MUL     U               ; sum below 1 for u on its side (fit)
        ADD     CZ_M1 - X_SUB,X
        MUL     U
        ADD     CZ_M0 - X_SUB,X
        STORE   COEF + 6,X      ; X = 26, 28, 30 mod 32: COEF, COEF + 2, COEF + 4
        LOAD    INDEX
        ADD     K_TWO
        STORE   INDEX
        SL      11              ; bit 4 of X to the sign: set at 28 and 30, clear at 32 (mod 32)
        JN      cloop
cdone:  LOAD    CDE             ; B0 = c0 + cde de + F0 df: max|c0| + max|cde| + |F0| < 1/2
        MUL     DE
        ADD     C0
        STORE   B0
        LOAD    CZ_F0
        MUL     DF
        ADD     B0
        STORE   B0
        SR      1
        STORE   B0H
        LOAD    CZ_F1           ; B1 = c1 + F1 df: max|c1| + |F1| < 1/2
        MUL     DF
        ADD     C1
        STORE   B1

; --- 3. C_z = (W Az - Z_T)/(q S) -----------------------------------------------------------------
        LOAD    ZT_2            ; Z_T = (ZT_2 th + ZT_1) th: thrust a function of throttle only
        MUL     TH
        ADD     ZT_1
        MUL     TH
        STORE   ZT
        LOAD    QB              ; two ranges keep the quotient's numerator at full precision:
        SL      LOW_Q_SL        ;   q < 256: divide by 16 q (numerator shifted Q_SHIFT) ...
        STORE   DEN             ;   (0 <= q < 256: the rotation is an exact left shift)
        LOAD    QB
        SUB     K_16TH
        JN      qset            ;   (X is 0 mod 32 from the Mach loop: shift count Q_FIELD)
        LOAD    QB              ;   ... else: divide by q, numerator shifted 4 + Q_SHIFT
        STORE   DEN             ; (Q_SHIFT < 0, a high wing loading: 2^(4 + Q_SHIFT) q below
        LOAD    K_FOUR          ; 256, X = 4 + Q_SHIFT above; the fit's scales, words.py)
        STORE   INDEX
qset:   LOAD    WT
        MUL     AZ              ; W Az, |.| < 1/2 (W < WT_FS / 2)            FS 8 WT_FS lb
        SUB     ZT              ; less the thrust: q S C_z, |.| < 3/4
        SR      Q_FIELD,X
        DIV     DEN             ; saturated
        MUL     C_QS            ; C_QS < 1/2: |CZW| < 1/2
        STORE   CZW
        .include "generated/pitch.inc"  ; beyond the report, alpha69 fit --pitch-rate: less the
                                ; q term C_z_q q c/(2V) (empty without it)

; --- 4. Method II and the weight, unless |Az| < 0.5 g ---------------------------------------
        LOAD    K_HALF          ; five uses below: a scratchpad copy saves a word on each
        STORE   HALF
        LOAD    AZ              ; |Az| < 0.5 g, as Az^2 < (0.5 g)^2 (-8 g squared reads -1: a
        MUL     AZ              ; hold too)
        SUB     K_AZ2
        JN      method3         ; small |Az|: hold alpha_i and the weight (V.1.2)
        LOAD    ALPHAI          ; a = alpha_i / 0.5 rad, |a| <= 1
        MUL     ALPHAI
        STORE   T1              ; a^2
        MUL     K_48
        SUB     HALF
        MUL     ALPHAI          ; -sin(alpha) = a^3/48 - a/2, |.| < 0.48
        MUL     AZ
        SR      1
        STORE   T2              ; -Az sin/2
        LOAD    T1
        SR      4
        SUB     HALF            ; -cos(alpha)/2 = a^2/16 - 1/2
        MUL     AX
        SR      1               ; Ax at FS 4 g -> FS 8 g, |.| < 1/4
        ADD     T2
        ADD     KH              ; -f/2 = -(Ax cos + Az sin - K)/2, |.| < 0.25 + 0.24 + 0.26
        DIV     AZ              ; chord-Newton, damped: df/dalpha ~ 2 Az; step = (f/2)/Az rad
        SR      1
        STORE   T1              ; -step/4 in a's units
        LOAD    ALPHAI
        SR      2
        ADD     T1              ; (alpha_i - step)/4, |.| < 3/4
        DIV     K_QUARTER       ; alpha_i - step, saturated at +-0.5 rad
        STORE   ALPHAI
        LOAD    K_CZMIN         ; the weight is observable only with lift: hold it while
        SUB     CZW             ; C_z > -0.3 (high q, or negative g)
        JN      method3
        LOAD    CZ_S3           ; C_z at alpha_i, halved: B0/2 + B1 s/2, with the shape
        MUL     ALPHAI          ; s(a)/2 = a (1/2 + a (S2 + S3 a)/2) (S2, S3 stored halved):
        ADD     CZ_S2           ; s itself may pass 1 where |a| nears 1, its half cannot
        MUL     ALPHAI          ; |(S2 + S3 a)/2| < 1 (fit)
        ADD     HALF            ; 1/2 + a (S2 + S3 a)/2, |.| < 1 (fit)
        MUL     ALPHAI          ; s/2 per 0.5 rad
        MUL     B1              ; |.| < 1/2
        ADD     B0H             ; B0/2 + B1 s/2, |.| < 3/4: the weight that explains Az is
        DIV     CZW             ; W C_z / (q S C_z measured): ratio/2, near 1/2
        JN      method3         ; a model C_z of the wrong sign tells nothing: hold
        SUB     HALF            ; e/2: relative weight error / 2, in [-1/2, 1/2)
        MUL     WT
        MUL     K_MF            ; x 2 k 2^7, k = T/tau: the increment in 2^-7 LSB steps
        ADD     WL
        STORE   T1
        SL      9               ; rotate the low 7 bits to the top, then sign-extend back:
        SR      9               ; the remainder -64..63 stays in WL ...
        STORE   WL
        LOAD    T1
        SUB     WL
        SR      7               ; ... the rest carries into the high word
        ADD     WT              ; |.| < 1/2 + 6 LSB
        DIV     HALF            ; clamp: twice the weight, saturated, ...
        SR      1               ; ... halved: the weight stays below WT_FS / 2
        STORE   WT

; --- 5. Method III: true alpha ----------------------------------------------------------------
method3: LOAD   CZ_S3           ; alpha = s - a^2 (S2 + S3 a): a fixed-point step from last
        MUL     ALPHA           ; frame's alpha (s is nearly the identity)
        ADD     CZ_S2
        MUL     ALPHA
        MUL     ALPHA
        STORE   T1              ; a^2 (S2 + S3 a) / 2 (S2, S3 halved), |.| < 1/2 (fit)
        LOAD    CZW             ; C_z measured less B0: |.| < 1
        SUB     B0
        DIV     B1              ; s(alpha) = (C_z - B0)/B1 per 0.5 rad, saturated
        SR      1
        SUB     T1              ; alpha / 2
        DIV     HALF            ; alpha, saturated at +-0.5 rad (28.6 deg)
        STORE   ALPHA

; --- 6. wait for the real-time interrupt ---------------------------------------------------------
idle:   JMP     idle

; --- constants --------------------------------------------------------------------------------
K_LAG:  .fix    1.0 - 64.0 * 0.02 * 16.0 * 32.174 / 8192.0, 15    ; 1 - T/tau, tau = 0.249 s
; Two chains of constants share words: a constant is bits 15..6 in its word and bits 5..0 in the
; next (W5), so a constant whose low six bits are zero ends in the next constant's high word when
; that word's low six bits are zero too (0x100, 0x080, 0), and K_TWO's low bits (2) are K_AZ2's
; high word (0x0080 = 2 << 6).
K_16TH: .word   0x0800 >> 6     ; 1/16 = 0x0800: 256 lb/ft^2 of q
K_HALF: .word   0x4000 >> 6     ; 1/2 = 0x4000
K_QUARTER: .word 0x2000 >> 6    ; 1/4 = 0x2000
K_FOUR: .word   0, Q_HIGH_X     ; 4 (4 + Q_SHIFT for Q_SHIFT < 0): X above 256 lb/ft^2 of q
K_TWO:  .word   0               ; 2
K_AZ2:  .word   0x0080 >> 6     ; 1/256 = 0x0080: (0.5 g)^2 at FS (8 g)^2
K_DV:   .word   0, 8            ; 8: 2^15/(8 x 64) = 64 = (T/tau) x FS_V / (2 T FS_VD)
K_48:   .fix    1.0 / 48.0, 15
K_MF:   .fix    2.0 * (0.02 / 180.0) * 128.0, 15  ; 2 k 2^7, k = T/tau, tau = 180 s

; --- the aircraft: C_z polynomial, thrust polynomial, scales (generated by alpha69 fit) ---------
        .include "generated/appendix.inc"
