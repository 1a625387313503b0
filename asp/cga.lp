% The CGA domain: actions with preconditions and effects, planned step by
% step (clingo multi-shot: base, then step(t) and check(t) for t = 1, 2, ...;
% query(t) is switched on for the horizon being tried).
%
% The rules of the test live here, not in Python:
% - an item is asked, then (after a silence) its options are repeated by
%   voice and shown on the touchscreen; a second silence skips it;
% - after two unanswered (skipped) items the clinician is called;
% - a patient out of view is called back before anything else is asked.
% Planning is optimistic: after asking, the answer is expected; a deviation
% (silence, patient lost) is seen by Monitoring and the plan is made again
% from the observed state.

#program base.
#defined old/2.
#defined silenced0/1.
#defined called0/0.
#defined present0/0.
#defined skipped0/1.
#defined tries0/2.
#defined flag0/1.
holds(greeted,0)    :- flag0("greeted").
holds(introduced,0) :- flag0("introduced").
holds(goodbye,0)    :- flag0("goodbye").
holds(stored,0)     :- flag0("stored").
holds(notified,0)   :- flag0("notified").
holds(present,0)    :- present0.
holds(called,0)     :- called0.
holds(done(I),0)    :- done0(I).
holds(skipped(I),0) :- skipped0(I).
holds(silenced(I),0):- silenced0(I).
holds(tries(I,N),0) :- tries0(I,N).
holds(tries(I,0),0) :- item(I,_), not done0(I), not tries_known(I).
tries_known(I)      :- tries0(I,_).

action(greet; introduce; call_back; call_clinician; goodbye; store_results; notify_clinician).
action(ask(I); repeat_options(I); record_answer(I); skip_item(I)) :- item(I,_), not done0(I).

#program step(t).
1 { occurs(A,t) : action(A) } 1.

% Preconditions (each a constraint on doing A at step t from the state at t-1).
:- occurs(greet,t), not holds(present,t-1).
:- occurs(greet,t), holds(greeted,t-1).
:- occurs(introduce,t), not holds(greeted,t-1).
:- occurs(introduce,t), holds(introduced,t-1).
:- occurs(ask(I),t), not holds(introduced,t-1).
:- occurs(ask(I),t), not holds(tries(I,0),t-1).
:- occurs(ask(I),t), item(I,O), item(J,P), P < O, not holds(done(J),t-1).
:- occurs(repeat_options(I),t), not holds(tries(I,1),t-1).
:- occurs(record_answer(I),t), holds(tries(I,0),t-1).
:- occurs(record_answer(I),t), holds(silenced(I),t-1).
:- occurs(skip_item(I),t), not holds(tries(I,2),t-1).
:- occurs(skip_item(I),t), not holds(silenced(I),t-1).
:- occurs(A,t), A = (ask(I);repeat_options(I);record_answer(I);skip_item(I)), holds(done(I),t-1).
% Talking to the patient needs the patient.
:- occurs(A,t), talks(A), not holds(present,t-1).
talks(greet; introduce; goodbye).
talks(ask(I); repeat_options(I); record_answer(I)) :- item(I,_).
:- occurs(call_back,t), holds(present,t-1).
:- occurs(call_clinician,t), holds(called,t-1).
:- occurs(call_clinician,t), #count{ I : holds(skipped(I),t-1) } < 2.
% Two unanswered items: the clinician before anything else.
:- occurs(A,t), talks(A), #count{ I : holds(skipped(I),t-1) } >= 2, not holds(called,t-1).
:- occurs(goodbye,t), item(I,_), not holds(done(I),t-1).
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
holds(done(I),t)      :- occurs(record_answer(I),t).
holds(done(I),t)      :- occurs(skip_item(I),t).
holds(skipped(I),t)   :- occurs(skip_item(I),t).
holds(present,t)      :- occurs(call_back,t).
holds(called,t)       :- occurs(call_clinician,t).
holds(goodbye,t)      :- occurs(goodbye,t).
holds(stored,t)       :- occurs(store_results,t).
holds(notified,t)     :- occurs(notify_clinician,t).

% Inertia, except what an action changes.
holds(F,t) :- holds(F,t-1), not changed(F,t).
changed(tries(I,N),t)   :- holds(tries(I,N),t-1), occurs(ask(I),t).
changed(tries(I,N),t)   :- holds(tries(I,N),t-1), occurs(repeat_options(I),t).
changed(silenced(I),t)  :- holds(silenced(I),t-1), occurs(repeat_options(I),t).
changed(silenced(I),t)  :- holds(silenced(I),t-1), occurs(skip_item(I),t).

% Stability: when replanning, keep what the previous plan said (old/2 facts).
:~ occurs(A,t), not old(A,t). [1@1,A,t]

#program check(t).
#external query(t).
goal_missing(notified,t) :- query(t), not holds(notified,t).
goal_missing(item(I),t)  :- query(t), item(I,_), not holds(done(I),t).
goal_missing(clinician,t):- query(t), #count{ I : holds(skipped(I),t) } >= 2, not holds(called,t).
:- goal_missing(_,t).
