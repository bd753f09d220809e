;; MuRAL dissertation, Appendix A.2, Givengo plan (skeletal); layout in Sec. 3.7, Fig. 3.17.
;; Restored: closing parens lost in PDF extraction (roles), each marked "; restored".
;; Step numbers 10, 20, 30 and the "end step N" comments are as printed.
(plan Givengo
  (rotation-limit 120 15)
  (step 10
    ;;------
    ;; A passes the ball to B
    ;;-----
    (precondition
      (timeout 50)
      (role A -1 ;; view angle=56.3099
        (has-ball A)
        (in-rectangle-rel B 5.96 -2.63 8.74 -6.8 12.9 -4.02 10.12 0.14)
      ) ; restored
      (role B -1 ;; view angle=225
        (not has-ball B)
        (in-rectangle-rel A 13.44 -1.41 9.9 2.12 6.36 -1.41 9.9 -4.95)
      ) ; restored
    ) ;; end precondition
    (postcondition
      (timeout 50)
      (role A -1 ;; view angle=56.3099
        (has-ball B)
      ) ;;
      (role B -1 ;; view angle=225
        (ready-to-receive-pass B)
        (has-ball B)
      ) ;;
    ) ;; end postcondition
    (application-knowledge)
  ) ; end step 1
  (step 20
    ;;-----
    ;; A runs to its new location
    ;;-----
    (precondition
      (timeout 15)
      (role A -1 ;; view angle=56.3099
        (has-ball B)
      ) ;;
      (role B -1 ;; view angle=225
        (has-ball B)
      ) ;;
    ) ;; end step 2
    (postcondition
      (timeout 35)
      (role A -1 ;; view angle=56.3099
        (in-rectangle-rel A 3.74 7.9 6.52 3.74 10.68 6.52 7.9 10.68)
      ) ;;
      (role B -1 ;; view angle=225
        (in-rectangle-rel A 7.78 -9.9 4.24 -6.36 0.71 -9.9 4.24 -13.44)
      ) ; restored
    ) ;; end postcondition
    (application-knowledge)
  ) ;; end step 1
  (step 30
    ;; B passes the ball back to A
    ;;-----
    (precondition
      (timeout 25)
      (role A -1 ;; view angle=56.3099
        (has-ball B)
      ) ;;
      (role B -1 ;; view angle=225
        (has-ball B)
      ) ;;
    ) ;; end preconditions
    (postcondition
      (timeout 30)
      (role A -1 ;; view angle=56.3099
        (ready-to-receive-pass A)
        (has-ball A)
      ) ;;
      (role B -1 ;; view angle=225
        (has-ball A)
      ) ;;
    ) ;; end postconditions
    (application-knowledge)
  ) ;; end step 3
) ; end of Givengo plan
