# contactplan/sim
