// FMI 3.0 co-simulation glue: see fmi2_glue.cpp (placeholder until the FMI 3 variant).
