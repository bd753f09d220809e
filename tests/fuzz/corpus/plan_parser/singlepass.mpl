;; MuRAL dissertation, Appendix A.3, Singlepass plan (skeletal); layout in Sec. 3.7, Fig. 3.18.
;; Restored: closing parens lost in PDF extraction (roles), each marked "; restored".
(plan Singlepass
  (rotation-limit 120 15)
  (step 10
    ;;-----
    ;; A passes the ball to B
    ;;-----
    (precondition
      (timeout 15)
      (role A 10 ;; view angle=90
        (has-ball A)
        (in-rectangle-rel B 12.5 2.5 12.5 -2.5 17.5 -2.5 17.5 2.5)
      ) ; restored
      (role B -1 ;; view angle=270
        (not has-ball B)
        (in-rectangle-rel A 17.5 -2.5 17.5 2.5 12.5 2.5 12.5 -2.5)
      ) ; restored
    ) ;; end precondition
    (postcondition
      (timeout 40)
      (role A -1
        (has-ball B)
      ) ;;
      (role B -1
        (ready-to-receive-pass B)
        (has-ball B)
      ) ;;
    ) ;; end postcondition
  ) ; end step 1
) ; end of Singlepass plan
