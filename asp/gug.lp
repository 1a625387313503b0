% The timed Get Up & Go domain (Podsiadlo & Richardson, 1991), in the layout
% of asp/cga.lp (base, step(t), check(t) with the external query(t)).
%
% The robot greets the patient, explains the test, gives the instructions,
% says "go"; the patient stands up, walks three metres, turns, walks back
% and sits down while the body tracker follows them (the HMC agent writes
% the time into the DSR: walked); then goodbye, the results stored, the
% clinician told. Planning is optimistic: after "go" the walk is expected;
% a patient out of view is called back first, and the walk is started again.

#program base.
#defined old/2.
#include "gug_state.lp".

action(greet; introduce; instruct; start_walk; wait_walk; call_back; goodbye; store_results;
       notify_clinician).
talks(greet; introduce; instruct; start_walk; goodbye).

% Steps still needed: one per flag not yet set ("walked" comes with start_walk).
lb(N) :- N = #count{ F : fluent(F,_), F != walked, not holds(F,0);
                     back : not holds(present,0), not holds(walking,0) }.

#program step(t).
1 { occurs(A,t) : action(A) } 1.
:- occurs(greet,t), holds(greeted,t-1).
:- occurs(introduce,t), not holds(greeted,t-1).
:- occurs(introduce,t), holds(introduced,t-1).
:- occurs(instruct,t), not holds(introduced,t-1).
:- occurs(instruct,t), holds(instructed,t-1).
:- occurs(start_walk,t), not holds(instructed,t-1).
:- occurs(start_walk,t), holds(walked,t-1).
:- occurs(start_walk,t), holds(walking,t-1).      % never "go!" twice to a walking patient
% Waiting for a walk under way (replanned during it: e.g. the camera lost the
% patient, who has turned to walk back): nothing is said, nobody is called back.
:- occurs(wait_walk,t), not holds(walking,t-1).
:- occurs(wait_walk,t), holds(walked,t-1).
:- occurs(call_back,t), holds(walking,t-1), not holds(walked,t-1).
:- occurs(goodbye,t), not holds(walked,t-1).
:- occurs(goodbye,t), holds(goodbye,t-1).
:- occurs(store_results,t), not holds(goodbye,t-1).
:- occurs(store_results,t), holds(stored,t-1).
:- occurs(notify_clinician,t), not holds(stored,t-1).
:- occurs(notify_clinician,t), holds(notified,t-1).
:- occurs(A,t), talks(A), not holds(present,t-1).
:- occurs(call_back,t), holds(present,t-1).

holds(greeted,t)    :- occurs(greet,t).
holds(introduced,t) :- occurs(introduce,t).
holds(instructed,t) :- occurs(instruct,t).
holds(walking,t)    :- occurs(start_walk,t).
holds(walked,t)     :- occurs(start_walk,t).
holds(walked,t)     :- occurs(wait_walk,t).
holds(present,t)    :- occurs(call_back,t).
holds(goodbye,t)    :- occurs(goodbye,t).
holds(stored,t)     :- occurs(store_results,t).
holds(notified,t)   :- occurs(notify_clinician,t).
holds(F,t) :- holds(F,t-1).

:~ occurs(A,t), not old(A,t). [1@1,A,t]

#show occurs/2.
#show holds/2.

#program check(t).
#external query(t).
:- query(t), not holds(notified,t).
