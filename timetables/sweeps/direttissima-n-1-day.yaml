# N-1 study of the whole Direttissima day (EN 50388 asks for every single substation
# outage): the base, then each of the 16 substations out of service in turn, each run the
# full timetable (134 trips, 1 s step). 17 runs of about 1.5 min each: ~13 min on two
# workers. direttissima-n-1.yaml is the same study over the morning peak only.
name: direttissima-n-1-day
study: n-1
scenario: ../direttissima.yaml
