;; The worked example of docs/worker.md: A dribbles 6-12 m ahead, then passes to B, who
;; waits ahead of A and to the side. Regions are relative: x along the role's view when the
;; plan is first matched, y across it (the Soccer Server's y grows clockwise from x).
(plan Dribblepass
  (rotation-limit 120 15)
  (step 10
    (precondition
      (timeout 15)
      (role A 10
        (has-ball A)
        (in-rectangle-rel B 9 5 15 5 15 11 9 11))
      (role B -1
        (not has-ball B)
        (in-rectangle-rel A 11.5 -3 17.5 -3 17.5 3 11.5 3)))
    (postcondition
      (timeout 60)
      (role A -1
        (in-rectangle-rel A 6 -3 12 -3 12 3 6 3)
        (has-ball A))
      (role B -1
        (in-rectangle-rel A 3 1 11 1 11 9 3 9))))
  (step 20
    (precondition
      (timeout 20)
      (role A -1
        (has-ball A))
      (role B -1
        (not has-ball B)))
    (postcondition
      (timeout 40)
      (role A -1
        (has-ball B))
      (role B -1
        (ready-to-receive-pass B)
        (has-ball B)))))
