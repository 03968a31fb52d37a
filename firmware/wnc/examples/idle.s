; idle.s -- compute, then wait in an idle loop for the 20 ms real-time interrupt.
;
; The interrupt sends the program back to address 0 every 20 ms (40,000 clocks) and clears
; nothing (W10), so scratchpad words carry state from frame to frame:
;   FRAMES  counts the frames since power-up;
;   Y       follows the input U through a first-order lag: y <- y + (u - y) / 8 every frame.

        .input  U, 1
        .output Y, 2
        .output FRAMES, 3

start:  LOAD    FRAMES              ; FRAMES <- FRAMES + 1
        ADD     one
        STORE   FRAMES
        LOAD    U                   ; Y <- Y + (U - Y) / 8
        SUB     Y
        SR      3
        ADD     Y
        STORE   Y
idle:   JMP     idle                ; 32 clocks per turn, until the interrupt

one:    .int    1
