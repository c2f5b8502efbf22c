# A URI without a password, the default poll.
database: postgresql://gyrocal_archiver@db.lab/gyrocal
journals: [{path: journal.sqlite, station: bay-1}]
