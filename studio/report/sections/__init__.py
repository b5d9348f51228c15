"""One module per report section, each a function from the results record to a Section."""
