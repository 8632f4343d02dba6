"""A toy classification benchmark audited with `audit` (the worked example of docs/plugins.md)."""
