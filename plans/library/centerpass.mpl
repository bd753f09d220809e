;; MuRAL dissertation, Appendix A.1, Centerpass plan (skeletal); layout in Sec. 3.7, Fig. 3.16.
;; Restored: closing parens lost in PDF extraction (roles, pre/postconditions), each marked "; restored".
;; Reconstructed: the appendix text lost the beginning of this plan (plan header, rotation-limit,
;; step 1 and its precondition). Every line written from Sec. 3.7 instead of the appendix is
;; marked ";; reconstructed". Step 1: A (with the ball) dribbles from R1 to R2 while B runs from
;; R3 to R4; step 2: A passes to B. R1 (75 0 10 20) and R3 (70 40 10 20) are chosen so that A
;; dribbles ~15-20 m along the touchline into the corner strip R2 (95 0 10 20) and B runs into R4
;; (86.25 20 17.5 30) in front of goal, matching the surviving postconditions. rotation-limit
;; 120 15 as in the other Appendix A plans.
;; in-rectangle-abs here is (x y width height) in the plans' abs frame: origin at the field
;; corner on the own goal line, x toward the opponent goal in [0,105], y in [0,68].
(plan Centerpass ;; reconstructed
  (rotation-limit 120 15) ;; reconstructed
  (step 1 ;; reconstructed
    ;;------ ;; reconstructed
    ;; A dribbles the ball from R1 to R2 while B runs from R3 to R4 ;; reconstructed
    ;;----- ;; reconstructed
    (precondition ;; reconstructed
      (timeout 30) ;; reconstructed
      (role A -1 ;; view angle=90 ;; reconstructed
        (has-ball A) ;; reconstructed
        (in-rectangle-abs A 75 0 10 20) ;; reconstructed
        (in-rectangle-abs B 70 40 10 20) ;; reconstructed
      ) ;; reconstructed
      (role B -1 ;; view angle=296.565 ;; reconstructed
        (not has-ball B) ;; reconstructed
        (in-rectangle-abs B 70 40 10 20) ;; reconstructed
        (in-rectangle-abs A 75 0 10 20) ;; reconstructed
      ) ;; reconstructed
    ) ;; end precondition ;; reconstructed
    (postcondition
      (timeout 50)
      (role A -1 ;; view angle=90
        (in-rectangle-abs A 95 0 10 20)
        (has-ball A)
      ) ;;
      (role B -1 ;; view angle=296.565
        (in-rectangle-abs B 86.25 20 17.5 30)
      ) ;;
    ) ; restored
    (application-knowledge)
  ) ;; end step
  (step 2
    ;;------
    ;; Player A passes the ball to player B
    ;; (fixed: the appendix says "player C", but Centerpass has only roles A and B)
    ;;-----
    (precondition
      (timeout 30)
      (role A -1 ;; view angle=90
        (in-rectangle-abs B 86.25 20 17.5 30)
      ) ;;
      (role B -1 ;; view angle=296.565
        (true B)
      ) ;;
    ) ; restored
    (postcondition
      (timeout 60)
      (role A -1
        (has-ball B)
      ) ;;
      (role B -1
        (ready-to-receive-pass B)
        (has-ball B)
      ) ; restored
    ) ; restored
    (application-knowledge)
  ) ;; end step
) ;; end of Centerpass plan
