; A workcell that is not the paper's: the table 0.6 m long (along x) and 0.7 m wide, its top
; 0.2 m high and centred at (0.55, 0.2), beside the arm's base at the origin. The camera hangs
; over this table's centre. Absent table fluents keep the default table (0.8 x 0.8 m, top at
; 0.145 m, centred at (0.65, 0)).
(define (problem moved-table)
  (:domain wipe)
  (:objects table plate1 - surface d1 d2 d3 - dirt)
  (:init
    (= (x table) 0.55) (= (y table) 0.2) (= (length table) 0.6) (= (width table) 0.7)
    (= (height table) 0.2)
    (= (x plate1) 0.6) (= (y plate1) 0.35) (= (radius plate1) 0.08)
    (on d1 table) (dirty d1) (= (x d1) 0.5) (= (y d1) 0.05) (= (radius d1) 0.02)
    (on d2 table) (dirty d2) (= (x d2) 0.65) (= (y d2) 0.1) (= (radius d2) 0.02)
    (on d3 plate1) (dirty d3) (= (x d3) 0.6) (= (y d3) 0.35) (= (radius d3) 0.015)
  )
  (:goal (and (not (dirty d1)) (not (dirty d2)) (not (dirty d3))))
)
