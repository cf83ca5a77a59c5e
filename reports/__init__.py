"""The pages a run or a campaign leaves behind: ``report.html`` (`run_report`, with its inlined
style and script in `assets` and the table drawn with the run's path in `table_svg`) and
``campaign.html`` (`campaign_report`). Pure presentation over the files written (traces, check
reports, pictures): no simulator, no solver.
"""
