% The CGA domain: actions with preconditions and effects, planned step by
% step (clingo multi-shot: base, then step(t) and check(t) for t = 1, 2, ...;
% query(t) is switched on for the horizon being tried).
%
% The rules of the test live here, not in Python:
% - an item is asked (question and options, said and shown on the panel);
%   after a first silence its options are repeated by voice and on the
%   touchscreen; a second silence skips it;
% - a request for help is answered by describing the options (no try lost);
% - after two unanswered (skipped) items the clinician is called;
% - a patient out of view is called back before anything else is said,
%   and the question they missed is asked again (no try lost).
% Planning is optimistic: after asking, an answer is expected (heard); a
% deviation (silence, help, the patient lost, an agent failing) is seen by
% Monitoring, which plans again from the observed state.

#program base.
#defined old/2.
% The state planned from: holds(F,0) from the lifted facts (Monitoring
% grounds only that file to observe the DSR).
#include "cga_state.lp".

% The items still to do, in the protocol's order: each is asked once the one
% before it is done (linear in the items, not quadratic).
todo(I,O)           :- item(I,O), not done0(I).
rank(I,R)           :- todo(I,O), R = #count{ J : todo(J,P), P < O; J : todo(J,O), J < I }.  % ties: by name
prev(J,I)           :- rank(J,R), rank(I,R+1).

action(greet; introduce; call_back; call_clinician; goodbye; store_results; notify_clinician).
action(ask(I); repeat_options(I); describe_options(I); repeat_question(I);
       record_answer(I); skip_item(I)) :- todo(I,_).
item_action(ask(I),I; repeat_options(I),I; describe_options(I),I; repeat_question(I),I;
            record_answer(I),I; skip_item(I),I) :- todo(I,_).
talks(greet; introduce; goodbye).
talks(ask(I); repeat_options(I); describe_options(I); repeat_question(I); record_answer(I)) :- todo(I,_).

% Bounding the horizon, item by item. cost(I,C): the fewest steps item I
% still needs from this state (ask + record; record; repeat + record; skip;
% describe + record; repeat the question + record). Items are done in order,
% so no action on item I can come before every step the items before it
% (and the greeting and introduction) need: before(I,B). With a plan of at
% most `slack` steps more than the lower bound lb/1, every action on I
% falls in B < t <= B + C + slack: each step grounds only the few items
% whose window it is in, not all of them (the planner widens the slack when
% no plan fits).
#const slack = 3.
cost(I,2) :- todo(I,_), holds(tries(I,0),0).
cost(I,1) :- todo(I,_), heard0(I).
cost(I,2) :- todo(I,_), silenced0(I), holds(tries(I,1),0).
cost(I,1) :- todo(I,_), silenced0(I), holds(tries(I,2),0).
cost(I,2) :- todo(I,_), helped0(I).
cost(I,2) :- todo(I,_), not holds(tries(I,0),0), not heard0(I), not silenced0(I), not helped0(I).
c(I,C)      :- todo(I,_), C = #min{ K : cost(I,K) }.
opening(N)  :- N = #count{ greeted : not holds(greeted,0); introduced : not holds(introduced,0) }.
prior(I,S)  :- rank(I,R), S = #sum{ C,J : rank(J,RJ), RJ < R, c(J,C) }.
before(I,B) :- prior(I,S), opening(P), B = P + S.
closing(N)  :- N = #count{ goodbye : not holds(goodbye,0); stored : not holds(stored,0);
                           notified : not holds(notified,0) }.
need_clinician :- #count{ I : skipped0(I) } >= 2, not holds(called,0).
extra(N)    :- N = #count{ back : not holds(present,0); clinician : need_clinician }.
items(S)    :- S = #sum{ C,I : c(I,C) }.
lb(N)       :- opening(P), closing(Q), extra(E), items(S), N = P + Q + E + S.
win(I,B,E)  :- before(I,B), c(I,C), E = B + C + slack.
last(I)     :- rank(I,R), not rank(_,R+1).
no_items    :- not todo(_,_).

% The fluents of an item still to do; only they change, and only in the
% item's window: outside it they keep their value (before) or the item is
% done (after), so they are not grounded there at all.
item_fluent(tries(I,N),I) :- todo(I,_), N = 0..2.
item_fluent(heard(I),I; silenced(I),I; helped(I),I; done(I),I; skipped(I),I) :- todo(I,_).

#program step(t).
live(I,t)  :- win(I,B,E), B < t, t <= E.
% was(F,t): an item fluent's value before step t (the initial one on entering the window).
was(F,t)   :- item_fluent(F,I), live(I,t), win(I,t-1,_), holds(F,0).
was(F,t)   :- item_fluent(F,I), live(I,t), not win(I,t-1,_), holds(F,t-1).
% done_by(J,t): item J was done before step t (J's fluents stop at its window's end E).
done_by(J,t) :- win(J,_,E), t-1 <= E, holds(done(J),t-1).
done_by(J,t) :- win(J,_,E), t-1 > E, holds(done(J),E).
finished(t)  :- last(I), done_by(I,t).
finished(t)  :- no_items.

1 { occurs(A,t) : action(A), not item_action(A,_) ; occurs(A,t) : item_action(A,I), live(I,t) } 1.

% Preconditions (each a constraint on doing A at step t from the state before it).
:- occurs(greet,t), holds(greeted,t-1).
:- occurs(introduce,t), not holds(greeted,t-1).
:- occurs(introduce,t), holds(introduced,t-1).
:- occurs(ask(I),t), not holds(introduced,t-1).
:- occurs(ask(I),t), not was(tries(I,0),t).
:- occurs(ask(I),t), prev(J,I), not done_by(J,t).
:- occurs(record_answer(I),t), not was(heard(I),t).
:- occurs(repeat_options(I),t), not was(tries(I,1),t).
:- occurs(repeat_options(I),t), not was(silenced(I),t).
:- occurs(describe_options(I),t), not was(helped(I),t).
:- occurs(repeat_question(I),t), was(tries(I,0),t).
:- occurs(repeat_question(I),t), was(heard(I),t).
:- occurs(repeat_question(I),t), was(silenced(I),t).
:- occurs(repeat_question(I),t), was(helped(I),t).
:- occurs(skip_item(I),t), not was(tries(I,2),t).
:- occurs(skip_item(I),t), not was(silenced(I),t).
:- occurs(A,t), item_action(A,I), was(done(I),t).
% Talking to the patient needs the patient.
:- occurs(A,t), talks(A), not holds(present,t-1).
:- occurs(call_back,t), holds(present,t-1).
:- occurs(call_clinician,t), holds(called,t-1).
:- occurs(call_clinician,t), not holds(skips(2),t-1).
% Two unanswered items: the clinician before anything else is said.
:- occurs(A,t), talks(A), holds(skips(2),t-1), not holds(called,t-1).
:- occurs(goodbye,t), not finished(t).
:- occurs(goodbye,t), holds(goodbye,t-1).
:- occurs(store_results,t), not holds(goodbye,t-1).
:- occurs(store_results,t), holds(stored,t-1).
:- occurs(notify_clinician,t), not holds(stored,t-1).
:- occurs(notify_clinician,t), holds(notified,t-1).

% Effects.
holds(greeted,t)      :- occurs(greet,t).
holds(introduced,t)   :- occurs(introduce,t).
holds(tries(I,1),t)   :- occurs(ask(I),t).
holds(tries(I,2),t)   :- occurs(repeat_options(I),t).
holds(heard(I),t)     :- occurs(ask(I),t).
holds(heard(I),t)     :- occurs(repeat_options(I),t).
holds(heard(I),t)     :- occurs(describe_options(I),t).
holds(heard(I),t)     :- occurs(repeat_question(I),t).
holds(done(I),t)      :- occurs(record_answer(I),t).
holds(done(I),t)      :- occurs(skip_item(I),t).
holds(skipped(I),t)   :- occurs(skip_item(I),t).
skipping(t)           :- occurs(skip_item(_),t).
holds(skips(N+1),t)   :- skipping(t), holds(skips(N),t-1), N < 2.
holds(skips(2),t)     :- skipping(t), holds(skips(2),t-1).
holds(present,t)      :- occurs(call_back,t).
holds(called,t)       :- occurs(call_clinician,t).
holds(goodbye,t)      :- occurs(goodbye,t).
holds(stored,t)       :- occurs(store_results,t).
holds(notified,t)     :- occurs(notify_clinician,t).

% Inertia, except what an action changes: the test's fluents at every step,
% an item's only in its window; a done item's fluents are not carried at all
% (the planner fills the plan's states in from state 0).
global(greeted; introduced; goodbye; stored; notified; present; called).
global(skips(N)) :- N = 0..2.
holds(F,t) :- global(F), holds(F,t-1), not changed(F,t).
holds(F,t) :- was(F,t), not changed(F,t).
changed(skips(N),t)     :- holds(skips(N),t-1), skipping(t).
changed(tries(I,N),t)   :- was(tries(I,N),t), occurs(ask(I),t).
changed(tries(I,N),t)   :- was(tries(I,N),t), occurs(repeat_options(I),t).
changed(silenced(I),t)  :- was(silenced(I),t), occurs(repeat_options(I),t).
changed(silenced(I),t)  :- was(silenced(I),t), occurs(skip_item(I),t).
changed(helped(I),t)    :- was(helped(I),t), occurs(describe_options(I),t).
% Nothing is done to a finished item: its fluents stop there.
changed(tries(I,N),t)   :- was(tries(I,N),t), holds(done(I),t).
changed(heard(I),t)     :- was(heard(I),t), holds(done(I),t).
changed(silenced(I),t)  :- was(silenced(I),t), holds(done(I),t).
changed(helped(I),t)    :- was(helped(I),t), holds(done(I),t).

% Fewest clinician calls first; then, when replanning, keep what the
% previous plan said (old/2 facts). The horizon is already the shortest.
:~ occurs(call_clinician,t). [1@3,t]
:~ occurs(A,t), not old(A,t). [1@1,A,t]

#show occurs/2.
#show holds/2.

#program check(t).
#external query(t).
goal_missing(notified,t) :- query(t), not holds(notified,t).
goal_missing(items,t)    :- query(t), last(I), win(I,_,E), t <= E, not holds(done(I),t).
goal_missing(items,t)    :- query(t), last(I), win(I,_,E), t > E, not holds(done(I),E).
goal_missing(clinician,t):- query(t), holds(skips(2),t), not holds(called,t).
:- goal_missing(_,t).
