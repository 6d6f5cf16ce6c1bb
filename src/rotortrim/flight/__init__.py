"""Flight from a trim: free flight with pilot inputs and a rate-feedback SCAS (:mod:`.free`), and the linear
model at the trim (:mod:`.linear`). This layer sits above the simulator and beside the trim problem: it takes
a settled state and the trim's controls, not a trim result (the front door, :mod:`rotortrim.api`, joins
them)."""
