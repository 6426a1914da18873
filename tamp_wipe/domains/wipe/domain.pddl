; tamp-wipe: wiping dirt off a table and loose plates with a sponge on an arm.
; Geometry (x, y, radius, stubbornness, ...) are static numeric fluents read by the
; framework; travel-cost and wipe-cost are derived from that geometry before planning.
(define (domain wipe)
  (:requirements :strips :typing :negative-preconditions :equality :numeric-fluents :action-costs)
  (:types location - object
          surface - location
          dirt - object)
  (:constants home - location)
  (:predicates
    (arm-at ?l - location)        ; the sponge hovers above ?l (or is parked at home)
    (free)                        ; the sponge touches nothing
    (in-contact ?s - surface)     ; the sponge presses on ?s
    (on ?d - dirt ?s - surface)
    (dirty ?d - dirt))
  (:functions
    (x ?o - object) (y ?o - object) (radius ?o - object) (stubbornness ?d - dirt)
    (length ?s - surface) (width ?s - surface) (height ?o - object) (mass ?p - surface)
    (travel-cost ?from - location ?to - location)
    (wipe-cost ?d - dirt)
    (total-cost))

  (:action approach
    :parameters (?from - location ?to - surface)
    :precondition (and (arm-at ?from) (free) (not (= ?from ?to)))
    :effect (and (not (arm-at ?from)) (arm-at ?to)
                 (increase (total-cost) (travel-cost ?from ?to))))

  (:action descend
    :parameters (?s - surface)
    :precondition (and (arm-at ?s) (free))
    :effect (and (not (free)) (in-contact ?s) (increase (total-cost) 1)))

  (:action wipe
    :parameters (?d - dirt ?s - surface)
    :precondition (and (in-contact ?s) (on ?d ?s) (dirty ?d))
    :effect (and (not (dirty ?d)) (increase (total-cost) (wipe-cost ?d))))

  (:action ascend
    :parameters (?s - surface)
    :precondition (and (in-contact ?s))
    :effect (and (not (in-contact ?s)) (free) (increase (total-cost) 1))))
