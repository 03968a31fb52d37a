; alpha.s -- the high-accuracy angle-of-attack program of AFFDL-TR-69-93, Figure 23,
; for the whole-number computer of Section V.4 (256 x 10-bit ROM, 31 x 16-bit scratchpad).
;
; Every 20 ms the real-time interrupt restarts this program at address 0 (4.3.2). One frame:
;   1. airspeed rate by pseudo-differentiation (lead-lag, IV.4.3) and
;      K = Vdot/g + hdot/V, the right-hand side of Method II (eq. 33 / 70)
;   2. the Mach polynomials c0(M), c1(M), cde(M) of the C_z model (alpha69 fit, quartic)
;   3. the normal-force ratio W Az/(q S) and the thrust term Z_T/(q S), Z_T from a throttle
;      polynomial (V.1.3)
;   4. unless |Az| is small (V.1.2-1.3): inertial alpha_i by Method II with the beta terms dropped
;      and cos a = 1 - a^2/2, sin a = a - a^3/6 (V.1.3), one chord-Newton step a frame; then the
;      weight (mass) from the Z-force equation at alpha_i, heavily filtered (tau = 10 s)
;   5. true alpha from Method III (eq. 36) with the estimated weight: invert
;      C_z = B0 + B1 s(alpha), B0 = c0 + cde de + F0 df, B1 = c1 + F1 df
;   6. idle until the interrupt.
; Scales of every word are in docs/firmware.md; a word x/FS is the fraction x/FS * 2^15.

; --- A/D input words (4.3.5), written by the I/O unit; FS = full scale, in the channel's units
        .input  AZ, 1           ; Az_cg, specific force          FS 8 g
        .input  AX, 2           ; Ax_cg                          FS 4 g
        .input  VT, 3           ; true airspeed V_a              FS 4096 ft/s
        .input  HD, 4           ; altitude rate                  FS 4096 ft/s
        .input  MA, 5           ; Mach number                    FS 4
        .input  QB, 6           ; dynamic pressure               FS 4096 lb/ft^2
        .input  DE, 7           ; elevator position              FS 1 rad
        .input  DF, 8           ; flap position                  FS 1 rad
        .input  TH, 9           ; throttle position              FS 1
; --- D/A output words, read by the I/O unit
        .output ALPHA, 10       ; true alpha (Method III)        FS 0.5 rad
        .output ALPHAI, 11      ; inertial alpha_i (Method II)   FS 0.5 rad
        .output WT, 12          ; weight estimate, high word     FS 32768 lb
                                ; (preset at power-up: the initial condition of IV.4.8)
        .equ    AZ_FS, 8.0
        .equ    AX_FS, 4.0
        .equ    VT_FS, 4096.0
        .equ    HD_FS, 4096.0
        .equ    MA_FS, 4.0
        .equ    QB_FS, 4096.0
        .equ    DE_FS, 1.0
        .equ    DF_FS, 1.0
        .equ    TH_FS, 1.0
        .equ    ALPHA_FS, 0.5
        .equ    ALPHAI_FS, 0.5
        .equ    WT_FS, 32768.0

; --- state kept from frame to frame
        .reg    VP, 13          ; airspeed of the last frame (preset at power-up)
        .var    VD              ; filtered airspeed rate / 2               FS 8 g
        .var    WL              ; weight, low part: 2^-7 lb steps, -64..63 FS 32768 lb * 2^-22
; --- this frame
        .var    KH              ; K/2 = (Vdot/g + hdot/V)/2                FS 8 g
        .var    U               ; Mach variable u = (M - Mc)/Mr            FS 1
        .var    COEF, 5         ; c0, (t), c1, (t), cde: every other word  FS 8
        .equ    C0, COEF
        .equ    C1, COEF + 2
        .equ    CDE, COEF + 4
        .equ    T1, COEF + 1    ; temporaries in the table's gaps
        .equ    T2, COEF + 3
        .var    B0              ; c0 + cde de + F0 df + Z_T/(q S)          FS 8
        .var    B1              ; c1 + F1 df   (per alpha/0.5 rad)          FS 8
        .var    DEN             ; q, or 16 q below 256 lb/ft^2             FS 4096 lb/ft^2
        .var    CZW             ; W Az / (q S)                             FS 8
        .var    ZT              ; Z thrust                                 FS 2^18 lb

; --- 1. airspeed rate and K --------------------------------------------------------------------
start:  LOAD    VT              ; VD <- 0.92 VD + 31.8 (V - Vp): lead-lag s/(0.25 s + 1) on V,
        SUB     VP              ; kept at half scale; (V - Vp) * 2^15 / 1030 = 31.8 (V - Vp):
        DIV     K_DV            ; a gain above one without a left shift
        STORE   T1
        LOAD    VD
        MUL     K_LAG
        ADD     T1
        STORE   VD
        LOAD    VT
        STORE   VP
        LOAD    HD              ; hdot / V = sin(gamma), both at FS 4096 ft/s
        DIV     VT
        SR      4               ; sin(gamma)/16: (g hdot/V in g)/2 at FS 8 g
        ADD     VD
        STORE   KH              ; K/2

; --- 2. Mach polynomials (Horner in u, index register steps the three rows) ------------------
        LOAD    MA              ; u = (M/4 - Mc/4) / (Mr/4)
        SUB     K_MC
        DIV     K_MR
        STORE   U
        LOAD    K_FOUR          ; X = 4, 2, 0: rows cde, c1, c0
        STORE   INDEX
cloop:  LOAD    CZ_M4,X
        MUL     U
        ADD     CZ_M3,X
        MUL     U
        ADD     CZ_M2,X
        MUL     U
        ADD     CZ_M1,X
        MUL     U
        ADD     CZ_M0,X
        STORE   COEF,X
        LOAD    INDEX
        SUB     K_TWO
        STORE   INDEX
        JN      cdone
        JMP     cloop
cdone:  LOAD    CDE             ; B0 = c0 + cde de + F0 df
        MUL     DE
        ADD     C0
        STORE   B0
        LOAD    CZ_F0
        MUL     DF
        ADD     B0
        STORE   B0
        LOAD    CZ_F1           ; B1 = c1 + F1 df
        MUL     DF
        ADD     C1
        STORE   B1

; --- 3. W Az/(q S) and Z_T/(q S) -------------------------------------------------------------------
        LOAD    ZT_2            ; Z_T = (ZT_2 th + ZT_1) th: thrust a function of throttle only
        MUL     TH
        ADD     ZT_1
        MUL     TH
        STORE   ZT
        LOAD    QB              ; two ranges keep the quotient's numerator at full precision:
        SUB     K_Q256          ;   q < 256: divide by 16 q
        JN      lowq            ;   else:    numerator / 16, divide by q
        LOAD    QB
        STORE   DEN
        LOAD    K_FOUR
        JMP     qset
lowq:   LOAD    QB
        SL      4               ; q >= 0, so the rotation is an exact left shift
        STORE   DEN
        SUB     DEN             ; shift count 0
qset:   STORE   INDEX           ; the numerators' shift count
        LOAD    WT
        MUL     AZ              ; W Az                                      FS 2^18 lb
        SR      0,X
        DIV     DEN
        MUL     C_QS            ; x 128/S: -> C_z/8
        STORE   CZW
        LOAD    ZT
        SR      0,X
        DIV     DEN
        MUL     C_QS            ; Z_T/(q S), folded into the intercept: B0 <- B0 + Z_T/(q S)
        ADD     B0
        STORE   B0

; --- 4. Method II and the weight, unless |Az| < 0.5 g ---------------------------------------
        LOAD    AZ
        ADD     K_AZLIM
        JN      method2
        SUB     K_AZLIM
        SUB     K_AZLIM
        JN      method3         ; small |Az|: hold alpha_i and the weight (V.1.2)
method2: LOAD   ALPHAI          ; a = alpha_i / 0.5 rad
        MUL     ALPHAI
        STORE   T1              ; a^2
        MUL     K_96
        STORE   T2
        LOAD    K_HALF
        SR      1
        SUB     T2
        MUL     ALPHAI          ; sin(alpha)/2 = a/4 - a^3/96
        MUL     AZ
        STORE   T2              ; Az sin/2
        LOAD    T1
        SR      4
        STORE   T1
        LOAD    K_HALF
        SUB     T1              ; cos(alpha)/2 = 1/2 - a^2/16
        MUL     AX
        SR      1               ; Ax at FS 4 g -> FS 8 g
        ADD     T2
        SUB     KH              ; f/2 = (Ax cos + Az sin - K)/2        (eq. 70)
        DIV     AZ              ; chord-Newton: df/dalpha ~ Az; step = 2 f/Az in a's units
        SL      2               ; = 4 (f/2)/Az (a rotation: exact to 3 LSB for a negative step)
        STORE   T1
        LOAD    ALPHAI
        SUB     T1
        STORE   ALPHAI
        LOAD    K_CZMIN         ; the weight is observable only with lift: hold it while
        SUB     CZW             ; C_z > -0.3 (high q, or negative g)
        JN      method3
        LOAD    CZ_S3           ; C_z at alpha_i: B0 + B1 s(a), s(a) = a + a^2 (S2 + S3 a)
        MUL     ALPHAI
        ADD     CZ_S2
        MUL     ALPHAI
        MUL     ALPHAI
        ADD     ALPHAI
        MUL     B1
        ADD     B0              ; the weight that explains Az: W (C_z + Z_T/qS) / (W Az/qS)
        SR      1
        DIV     CZW             ; ratio/2, near 1/2
        SUB     K_HALF          ; e/2: relative weight error / 2
        MUL     WT
        MUL     K_MF            ; x 2 k 2^7, k = T/tau: the increment in 2^-7 lb steps
        ADD     WL
        STORE   T1
        SL      9               ; rotate the low 7 bits to the top, then sign-extend back:
        SR      9               ; the remainder -64..63 stays in WL ...
        STORE   WL
        LOAD    T1
        SUB     WL
        SR      7               ; ... the rest carries into the high word
        ADD     WT
        STORE   WT

; --- 5. Method III: true alpha ----------------------------------------------------------------
method3: LOAD   CZ_S3           ; alpha = s - a^2 (S2 + S3 a): a fixed-point step from last
        MUL     ALPHA           ; frame's alpha (s is nearly the identity)
        ADD     CZ_S2
        MUL     ALPHA
        MUL     ALPHA
        STORE   T1
        LOAD    CZW             ; C_z needed = (W Az - Z_T)/(q S), less B0
        SUB     B0
        DIV     B1              ; s(alpha) = (C_z - B0)/B1
        SUB     T1
        STORE   ALPHA

; --- 6. wait for the real-time interrupt ---------------------------------------------------------
idle:   JMP     idle

; --- constants --------------------------------------------------------------------------------
K_DV:   .int    1030            ; 2^15/1030 = 31.8 = (T/tau) x FS_V / (T FS_A) / 2, T = 0.02 s
K_LAG:  .fix    0.92, 15        ; 1 - T/tau, tau = 0.25 s
K_FOUR: .int    4
K_TWO:  .int    2
K_Q256: .fix    256.0 / 4096.0, 15
K_AZLIM: .fix   0.5 / 8.0, 15   ; 0.5 g
K_96:   .fix    1.0 / 96.0, 15
K_HALF: .fix    0.5, 15
K_CZMIN: .fix   -0.3 / 8.0, 15   ; C_z below which the weight is held
K_MF:   .fix    2.0 * (0.02 / 60.0) * 128.0, 15   ; 2 k 2^7, k = T/tau, tau = 60 s

; --- the aircraft: C_z polynomial, thrust polynomial, wing area (generated by alpha69 fit) ---
        .include "generated/appendix.inc"
