//! fmpy, the reference Python importer: validation, simulation with an input file, a Python
//! master loop against `gsa cosim`'s coupling, and the shipped SSP file.
