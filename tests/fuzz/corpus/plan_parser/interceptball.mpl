;; MuRAL dissertation, Appendix A.5, Interceptball plan.
;; Restored: the closing paren of step 2, lost in PDF extraction, marked "; restored".
(plan Interceptball
  (step 1
    (precondition
      (role A -1
        (true A)
      ) ;; end role A
    ) ;; end precondition
    (postcondition
      (timeout 50)
      (role A -1
        (has-ball A)
      ) ;; end role A
    ) ;; end postcondition
    (application-knowledge
      (case Interceptball A 1
        (action-sequence
          (intercept-ball A)
        ) ;; end action-sequence
      ) ;; end case
    ) ;; end application-knowledge
  ) ;; end step 1
  (step 2
    (goto 1)
  ) ; restored
) ;; end plan Interceptball
