% The timed Get Up & Go domain (Podsiadlo & Richardson, 1991), in the layout
% of asp/cga.lp (base, step(t), check(t) with the external query(t)).
%
% The robot greets the patient, explains the test, gives the instructions,
% says "go"; the patient stands up, walks three metres, turns, walks back
% and sits down while the body tracker follows them (the HMC agent writes
% the time into the DSR: walked); then goodbye, the results stored, the
% clinician told. Planning is optimistic: after "go" the walk is expected;
% a patient out of view is called back first, and the walk is started again.
% The protocol's items (do you use a walking aid?) are asked after the
% introduction and before the instructions, as in asp/cga.lp: asked, their
% options repeated after a silence, explained on a request for help, asked
% again after the patient was called back, skipped after a second silence.

#program base.
#defined old/2.
#include "gug_state.lp".

action(greet; introduce; instruct; start_walk; wait_walk; call_back; goodbye; store_results;
       notify_clinician).
talks(greet; introduce; instruct; start_walk; goodbye).

% The questions before the walk, from lift.lp's item/2 and the state of each.
todo(I)  :- item(I,_), not done0(I).
action(ask(I); repeat_options(I); describe_options(I); repeat_question(I); record_answer(I);
       skip_item(I)) :- todo(I).
talks(ask(I); repeat_options(I); describe_options(I); repeat_question(I); record_answer(I)) :- todo(I).
before(J,I) :- todo(I), todo(J), item(I,O), item(J,P), P < O.
cost(I,2)   :- todo(I), not heard0(I), not silenced0(I), not helped0(I).
cost(I,1)   :- todo(I), heard0(I).
cost(I,1)   :- todo(I), silenced0(I), tries0(I,2).
cost(I,2)   :- todo(I), silenced0(I), not tries0(I,2).
cost(I,2)   :- todo(I), helped0(I).
c(I,C)      :- todo(I), C = #min{ K : cost(I,K) }.

% Steps still needed: one per flag not yet set ("walked" comes with start_walk), two an item.
lb(N) :- N = #sum{ 1,F : fluent(F,_), F != walked, not holds(F,0);
                   1,back : not holds(present,0), not holds(walking,0); C,I : c(I,C) }.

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
holds(F,t) :- holds(F,t-1), not changed(F,t).

% The items: as in asp/cga.lp, without its windows (a timed test asks one or two).
:- occurs(ask(I),t), not holds(introduced,t-1).
:- occurs(ask(I),t), not holds(tries(I,0),t-1).
:- occurs(ask(I),t), before(J,I), not holds(done(J),t-1).
:- occurs(record_answer(I),t), not holds(heard(I),t-1).
:- occurs(repeat_options(I),t), not holds(tries(I,1),t-1).
:- occurs(repeat_options(I),t), not holds(silenced(I),t-1).
:- occurs(describe_options(I),t), not holds(helped(I),t-1).
:- occurs(repeat_question(I),t), holds(tries(I,0),t-1).
:- occurs(repeat_question(I),t), holds(heard(I),t-1).
:- occurs(repeat_question(I),t), holds(silenced(I),t-1).
:- occurs(repeat_question(I),t), holds(helped(I),t-1).
:- occurs(skip_item(I),t), not holds(tries(I,2),t-1).
:- occurs(skip_item(I),t), not holds(silenced(I),t-1).
:- occurs(A,t), item_action(A,I), holds(done(I),t-1).
:- occurs(instruct,t), todo(I), not holds(done(I),t-1).
item_action(ask(I),I; repeat_options(I),I; describe_options(I),I; repeat_question(I),I;
            record_answer(I),I; skip_item(I),I) :- todo(I).
holds(tries(I,1),t) :- occurs(ask(I),t).
holds(tries(I,2),t) :- occurs(repeat_options(I),t).
holds(heard(I),t)   :- occurs(ask(I),t).
holds(heard(I),t)   :- occurs(repeat_options(I),t).
holds(heard(I),t)   :- occurs(describe_options(I),t).
holds(heard(I),t)   :- occurs(repeat_question(I),t).
holds(done(I),t)    :- occurs(record_answer(I),t).
holds(done(I),t)    :- occurs(skip_item(I),t).
changed(tries(I,N),t) :- holds(tries(I,N),t-1), occurs(ask(I),t).
changed(tries(I,N),t) :- holds(tries(I,N),t-1), occurs(repeat_options(I),t).
changed(silenced(I),t):- holds(silenced(I),t-1), occurs(repeat_options(I),t).
changed(silenced(I),t):- holds(silenced(I),t-1), occurs(skip_item(I),t).
changed(helped(I),t)  :- holds(helped(I),t-1), occurs(describe_options(I),t).
changed(heard(I),t)   :- holds(heard(I),t-1), holds(done(I),t).

:~ occurs(A,t), not old(A,t). [1@1,A,t]

#show occurs/2.
#show holds/2.

#program check(t).
#external query(t).
:- query(t), not holds(notified,t).
:- query(t), todo(I), not holds(done(I),t).
