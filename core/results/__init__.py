"""What a trace returns: results with their errors and ledger, batch statistics, sums of components, report files written as one set."""
