"""Phase boundaries: thresholds traced in a parameter, mode switches and design by root-finding."""
