;; MuRAL dissertation, Appendix A.4, UEFA_Fourwaypass plan (skeletal); layout in Sec. 3.7, Fig. 3.19.
;; Restored: closing parens lost in PDF extraction (roles, pre/postconditions), each marked "; restored".
;; Roles whose only content is a commented-out condition (e.g. ";;(has-ball C)") have no conditions.
(plan UEFA_Fourwaypass
  (rotation-limit 120 30)
  (step 1
    ;;------
    ;; Player B passes the ball to player A
    ;;-----
    (precondition
      (timeout 40)
      (role A -1 ;; view angle=45
        (not has-ball A)
        (in-rectangle-rel B 3.54 -10.61 10.61 -17.68 17.68 -10.61 10.61 -3.54)
        (in-rectangle-rel C 14.14 0 21.21 -7.07 28.28 0 21.21 7.07)
      ) ; restored
      (role B -1 ;; view angle=135
        (has-ball B)
        (not has-ball C)
        (in-rectangle-rel A 10.61 17.68 3.54 10.61 10.61 3.54 17.68 10.61)
        (in-rectangle-rel C 10.61 -3.54 3.54 -10.61 10.61 -17.68 17.68 -10.61)
      ) ; restored
      (role C -1 ;; view angle=225
        (has-ball B)
        (in-rectangle-rel A 28.28 0 21.21 7.07 14.14 0 21.21 -7.07)
        (in-rectangle-rel B 17.68 10.61 10.61 17.68 3.54 10.61 10.61 3.54)
      ) ;;
    ) ; restored
    (postcondition
      (timeout 50)
      (role A -1 ;; view angle=45
        (ready-to-receive-pass A)
        (has-ball A)
      ) ; restored
      (role B -1 ;; view angle=135
        (has-ball A)
      ) ;;
      (role C -1 ;; view angle=225
        (has-ball A)
      ) ;;
    ) ; restored
    (application-knowledge)
  ) ;; end step
  (step 2
    ;;------
    ;; Player A passes the ball to player C
    (precondition
      (timeout 40)
      (role A -1 ;; view angle=45
        (has-ball A)
        (in-rectangle-rel C 14.14 0 21.21 -7.07 28.28 0 21.21 7.07)
      ) ; restored
      (role B -1 ;; view angle=135
        (true B)
      ) ;;
      (role C -1 ;; view angle=225
        (has-ball A)
        (in-rectangle-rel A 28.28 0 21.21 7.07 14.14 0 21.21 -7.07)
      ) ; restored
    ) ; restored
    (postcondition
      (timeout 50)
      (role A -1 ;; view angle=45
        (has-ball C)
      ) ;;
      (role B -1
        (true B)
      ) ; restored
      (role C -1 ;; view angle=225
        (ready-to-receive-pass C)
        (has-ball C)
      ) ;;
    ) ; restored
    (application-knowledge)
  ) ;; end step
  (step 3
    ;;------
    ;; Player A runs to its new location
    ;;-----
    (precondition
      (timeout 25)
      (role A -1 ;; view angle=45
        (has-ball C)
      ) ;;
      (role B -1 ;; view angle=135
        ;;(has-ball C)
      ) ;;
      (role C -1 ;; view angle=225
        (has-ball C)
      ) ;;
    ) ; restored
    (postcondition
      (timeout 60)
      (role A -1 ;; view angle=45
        ;;(has-ball C)
        (in-rectangle-rel C 14.14 0 21.21 -7.07 28.28 0 21.21 7.07)
        (in-rectangle-rel A 3.54 10.61 10.61 3.54 17.68 10.61 10.61 17.68)
      ) ;;
      (role B -1 ;; view angle=135
        (has-ball C)
      ) ;;
      (role C -1 ;; view angle=225
        (has-ball C)
        (in-rectangle-rel A 17.68 -10.61 10.61 -3.54 3.54 -10.61 10.61 -17.68)
      ) ;;
    )
  )
  (step 4
    ;;------
    ;; Player C passes the ball back to A
    ;;-----
    (precondition
      (timeout 25)
      (role A -1 ;; view angle=45
        ;;(has-ball C)
      ) ;;
      (role B -1 ;; view angle=135
        ;;(has-ball C)
      ) ;;
      (role C -1 ;; view angle=225
        (has-ball C)
      ) ;;
    ) ; restored
    (postcondition
      (timeout 60)
      (role A -1 ;; view angle=45
        (ready-to-receive-pass A)
        (has-ball A)
      ) ;;
      (role B -1 ;; view angle=135
        (has-ball A)
      ) ;;
      (role C -1 ;; view angle=225
        (has-ball A)
      ) ;;
    ) ; restored
  ) ;; end step
) ;; end of UEFA_Fourwaypass plan
