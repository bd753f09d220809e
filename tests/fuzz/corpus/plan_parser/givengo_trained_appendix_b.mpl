;; MuRAL dissertation, Appendix B, Givengo plan after training and learning (excerpt as printed).
;; Restored: closing parens lost in PDF extraction (opponent-constellation lists, one dribble-ball-rel), each marked "; restored".
;; OCR repairs: "(7 - 2)" -> (7 -2) and likewise for every "(i - j)"; "(20)" -> (2 0); "(72)" -> (7 2);
;; "(25)" -> (2 5); "(1 \ 1)" -> (1 1); "(-1 \ 0)" -> (-1 0); "(7\ 3)" -> (7 3); "3.75 - 3.75 5.25 - 3.75
;; 5.25 - 6.75" -> "3.75 -3.75 5.25 -3.75 5.25 -6.75"; the stray page-break line "(goto-area-rel A 2.24925
;; 8.44621 5.7359 4.85772" moved back into the third step-20 case; an "(opponent-constellation" line
;; followed directly by "(action-sequence" is an empty constellation. The printed ". . ." (cases left
;; out of step 10) and page number "209" are removed.
(plan Givengo
  (success 685)
  (failure 381)
  (rotation-limit 120 15)
  (step 10
    (precondition
      (timeout 50)
      (role A -1
        (has-ball A)
        (in-rectangle-rel B 5.96 -2.63 8.74 -6.8 12.9 -4.02 10.12 0.14)
      ) ;; end role A
      (role B -1
        (not has-ball B)
        (in-rectangle-rel A 13.44 -1.41 9.9 2.12 6.36 -1.41 9.9 -4.95)
      ) ;; end role B
    ) ;; end precondition
    (postcondition
      (timeout 50)
      (role A -1
        (has-ball B)
      ) ;; end role A
      (role B -1
        (has-ball B)
        (ready-to-receive-pass B)
      ) ;; end role B
    ) ;; end postcondition
    (application-knowledge
      (case Givengo A 10
        (grid-unit 1.5)
        (success 753)
        (failure 8)
        (rotation 0)
        (opponent-constellation) ; restored
        (action-sequence
          (pass-ball A B)
        ) ;; end action-sequence
      ) ;; end case
      (case Givengo A 10
        (grid-unit 1.5)
        (success 23)
        (failure 15)
        (rotation 0)
        (opponent-constellation
          (7 -2)
        ) ; restored
        (action-sequence
          (dribble-ball-rel A 6.75 0.75 6.75 -2.25)
          (pass-ball A B)
        ) ;; end action-sequence
      ) ;; end case
      (case Givengo A 10
        (grid-unit 1.5)
        (success 3)
        (failure 9)
        (rotation 0)
        (opponent-constellation
          (4 -3)
          (7 -1)
        ) ; restored
        (action-sequence
          (dribble-ball-rel A 3.75 0.75)
          (pass-ball A B)
        ) ;; end action-sequence
      ) ;; end case
      (case Givengo A 10
        (grid-unit 1.5)
        (success 8)
        (failure 12)
        (rotation -15)
        (opponent-constellation
          (5 -1)
        ) ; restored
        (action-sequence
          (dribble-ball-rel A 2.25 -0.75 2.25 -2.25 3.75 -2.25
                            3.75 -3.75 5.25 -3.75 5.25 -6.75) ; restored
          (pass-ball A B)
        ) ;; end action-sequence
      ) ;; end case
      (case Givengo A 10
        (grid-unit 1.5)
        (success 1)
        (failure 2)
        (rotation 10.4218)
        (opponent-constellation
          (7 1)
          (5 -2)
          (2 0)
        ) ; restored
        (action-sequence
          (dribble-ball-rel A 6.75 0.75)
          (pass-ball A B)
        ) ;; end action-sequence
      ) ;; end case
      (case Givengo A 10
        (grid-unit 1.5)
        (success 1)
        (failure 0)
        (rotation -69.4121)
        (opponent-constellation
          (0 5)
          (1 1)
          (0 1)
          (-1 0)
        ) ; restored
        (action-sequence
          (dribble-ball-rel A 0.75 -2.25)
          (pass-ball A B)
        ) ;; end action-sequence
      ) ;; end case
    ) ;; end application-knowledge
  ) ;; end step 10
  (step 20
    (precondition
      (timeout 15)
      (role A -1
        (has-ball B)
      ) ;; end role A
      (role B -1
        (has-ball B)
      ) ;; end role B
    ) ;; end precondition
    (postcondition
      (timeout 35)
      (role A -1
        (in-rectangle-rel A 3.74 7.9 6.52 3.74 10.68 6.52 7.9 10.68)
      ) ;; end role A
      (role B -1
        (in-rectangle-rel A 7.78 -9.9 4.24 -6.36 0.71 -9.9 4.24 -13.44)
      ) ;; end role B
    ) ;; end postcondition
    (application-knowledge
      (case Givengo A 20
        (grid-unit 1.5)
        (success 7)
        (failure 2)
        (rotation -69.3622)
        (opponent-constellation) ; restored
        (action-sequence
          (goto-area-rel A 8.71123 -0.715564 5.79803 -4.78339
                         9.86586 -7.6966 12.7791 -3.62877)
        ) ;; end action-sequence
      ) ;; end case
      (case Givengo A 20
        (grid-unit 1.5)
        (success 1)
        (failure 1)
        (rotation -60)
        (opponent-constellation
          (7 3)
        ) ; restored
        (action-sequence
          (goto-area-rel A 8.7116 0.711065 6.49894 -3.77649
                         10.9865 -5.98915 13.1992 -1.5016)
        ) ;; end action-sequence
      ) ;; end case
      (case Givengo A 20
        (grid-unit 1.5)
        (success 3)
        (failure 0)
        (rotation 10.4218)
        (opponent-constellation
          (7 2)
          (4 -1)
        ) ; restored
        (action-sequence
          (goto-area-rel A 2.24925 8.44621 5.7359 4.85772
                         9.32439 8.34437 5.83774 11.9329)
        ) ;; end action-sequence
      ) ;; end case
      (case Givengo A 20
        (grid-unit 1.5)
        (success 1)
        (failure 0)
        (rotation -3.57823)
        (opponent-constellation
          (5 2)
          (7 1)
          (-1 -1)
        )
        (action-sequence
          (goto-area-rel A 4.22576 7.65118 6.74071 3.32579
                         11.0661 5.84074 8.55115 10.1661)
        ) ;; end action-sequence
      ) ;; end case
      (case Givengo A 20
        (grid-unit 1.5)
        (success 1)
        (failure 0)
        (rotation -24.5782)
        (opponent-constellation
          (2 3)
          (2 5)
          (8 3)
          (3 0)
          (0 -1)
        ) ; restored
        (action-sequence
          (goto-area-rel A 6.68702 5.62862 7.48485 0.689236
                         12.4242 1.48706 11.6264 6.42644)
        ) ;; end action-sequence
      ) ;; end case
    ) ;; end application-knowledge
  ) ;; end step 20
  (step 30
    (precondition
      (timeout 25)
      (role A -1
        (has-ball B)
      ) ;; end role A
      (role B -1
        (has-ball B)
      ) ;; end role B
    ) ;; end precondition
    (postcondition
      (timeout 30)
      (role A -1
        (has-ball A)
        (ready-to-receive-pass A)
      ) ;; end role A
      (role B -1
        (has-ball A)
      ) ;; end role B
    ) ;; end postcondition
    (application-knowledge
      ;; similarity=0
      (case Givengo A 30
        (grid-unit 1.5)
        (success 686)
        (failure 381)
        (rotation 0)
        (opponent-constellation) ; restored
        (action-sequence
          (intercept-ball A)
        ) ;; end action-sequence
      ) ;; end case
    ) ;; end application-knowledge
  ) ;; end step 30
) ;; end plan Givengo
