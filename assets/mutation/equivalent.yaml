# yaml-language-server: $schema=../../bench/schemas/equivalent.schema.json
#
# Surviving mutants of the reference controller that a person reviewed and judged equivalent:
# no behaviour of the firmware on the bus can tell them from the original. `bench mutate`
# reports them apart and leaves them out of the kill rate; an id here that no longer names a
# mutant is reported as stale. Add an entry only with the reason it cannot be observed.
equivalent: []
