; tamp-wipe extension example: the sponge fills up and must be rinsed in a basin.
; The wipe domain plus sponge load levels: each wipe moves the load one level up; at the
; top level the sponge cannot wipe until `rinse` empties it. The levels (objects l0 l1 ...,
; (next-level li lj), (load l0)) are derived by the framework from the sponge's capacity and
; the dirt; problems never write them.
(define (domain wipe-rinse)
  (:requirements :strips :typing :negative-preconditions :equality :numeric-fluents :action-costs)
  (:types location - object
          surface basin - location
          dirt level - object)
  (:constants home - location)
  (:predicates
    (arm-at ?l - location)
    (free)
    (in-contact ?s - surface)
    (on ?d - dirt ?s - surface)
    (dirty ?d - dirt)
    (load ?l - level)
    (next-level ?lo - level ?hi - level)
    (empty-level ?l - level))
  (:functions
    (x ?o - object) (y ?o - object) (radius ?o - object) (stubbornness ?d - dirt)
    (length ?s - surface) (width ?s - surface) (height ?o - object) (mass ?p - surface)
    (sponge-capacity)
    (travel-cost ?from - location ?to - location)
    (wipe-cost ?d - dirt)
    (total-cost))

  (:action approach
    :parameters (?from - location ?to - location)
    :precondition (and (arm-at ?from) (free) (not (= ?from ?to)))
    :effect (and (not (arm-at ?from)) (arm-at ?to)
                 (increase (total-cost) (travel-cost ?from ?to))))

  (:action descend
    :parameters (?s - surface)
    :precondition (and (arm-at ?s) (free))
    :effect (and (not (free)) (in-contact ?s) (increase (total-cost) 1)))

  (:action wipe
    :parameters (?d - dirt ?s - surface ?lo - level ?hi - level)
    :precondition (and (in-contact ?s) (on ?d ?s) (dirty ?d) (load ?lo) (next-level ?lo ?hi))
    :effect (and (not (dirty ?d)) (not (load ?lo)) (load ?hi)
                 (increase (total-cost) (wipe-cost ?d))))

  (:action ascend
    :parameters (?s - surface)
    :precondition (and (in-contact ?s))
    :effect (and (not (in-contact ?s)) (free) (increase (total-cost) 1)))

  (:action rinse
    :parameters (?b - basin ?lo - level ?empty - level)
    :precondition (and (arm-at ?b) (free) (load ?lo) (empty-level ?empty))
    :effect (and (not (load ?lo)) (load ?empty) (increase (total-cost) 1))))
