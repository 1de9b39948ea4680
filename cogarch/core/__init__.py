"""The ground floor: errors, validated parameters, the one random stream, checked input files
and checked reading of saved state. Imports nothing else of cogarch."""
